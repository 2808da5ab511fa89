"""The physical model (Cook-Torrance microfacets with Fresnel) against its numpy twin, and
the Fresnel equation's own properties."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from scenes import assert_matches, expected_pixels, hits_for, quad_scene, sphere_scene
from wgshade.formats.rayfile import parse_scene
from wgshade.model.illumination import fresnel
from wgshade.scene.errors import InputError
from wgshade.scene.materials import BRASS, Material

PLASTIC = Material(ambient=(0.02, 0.03, 0.05), diffuse=(0.2, 0.35, 0.6), roughness=0.25,
                   index=1.6)
# Brass-like: n + ik per channel (red, green, blue), no diffuse term.
METAL = Material(ambient=(0.02, 0.02, 0.0), diffuse=(0.45, 0.29, 0.04), roughness=0.35,
                 conductor=((0.44, 0.53, 1.10), (3.70, 2.80, 1.80)))


def with_material(scene, material):
    return replace(scene, objects=[replace(scene.objects[0], material=material)])


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("fresnel_model", ["exact", "schlick"])
@pytest.mark.parametrize("material", [PLASTIC, METAL], ids=["dielectric", "conductor"])
def test_physical_model_matches_the_reference(renderer, mode, fresnel_model, material):
    scene = with_material(sphere_scene(mode=mode, model="physical", fresnel=fresnel_model,
                                       normalise="saturate"), material)
    hits = hits_for(scene)
    image = renderer.render(scene)
    mask = hits.interior(1) if mode == "flat" else hits.smooth_interior(1)
    expected = expected_pixels(scene, hits, mode)
    assert_matches(image, expected, mask)
    assert expected[mask].max() > 60   # lit, not black


def test_physical_differs_from_empirical_and_schlick_from_exact(renderer):
    scene = with_material(quad_scene(mode="phong"), METAL)
    empirical = renderer.render(scene).astype(int)
    exact = renderer.render(scene, model="physical").astype(int)
    schlick = renderer.render(scene, model="physical", fresnel="schlick").astype(int)
    assert np.abs(empirical - exact).max() > 20
    assert 0 < np.abs(exact - schlick).max() < 30


def test_fresnel_of_a_dielectric_and_a_metal():
    angles = np.radians(np.arange(0, 90, 0.5))
    glass = fresnel(np.cos(angles), (1.5,) * 3, (0.0,) * 3)[:, 0]
    assert glass[0] == pytest.approx(0.04)                 # ((n - 1) / (n + 1))^2
    assert np.all(np.diff(glass) >= -1e-12) and glass[-1] > 0.9   # rising to grazing
    brewster = np.arctan(1.5)   # p light vanishes there: half of s light's sin^2(i - t)
    refracted = np.pi / 2 - brewster
    assert fresnel(np.cos(brewster), (1.5,) * 3, (0.0,) * 3)[0] == \
        pytest.approx(0.5 * np.sin(brewster - refracted) ** 2)
    metal = fresnel(np.cos(angles), (0.44, 0.53, 1.1), (3.7, 2.8, 1.8))
    f0 = ((0.44 - 1) ** 2 + 3.7 ** 2) / ((0.44 + 1) ** 2 + 3.7 ** 2)
    assert metal[0, 0] == pytest.approx(f0)
    schlick = fresnel(np.cos(angles), (1.5,) * 3, (0.0,) * 3, "schlick")[:, 0]
    # Schlick's known error for glass: none at normal incidence, up to about 4% between
    assert schlick[0] == pytest.approx(glass[0])
    assert 0.01 < np.abs(schlick - glass).max() < 0.04


def test_scene_file_statements_and_their_errors(tmp_path):
    scene = parse_scene("model physical\nfresnel schlick\nsurface m roughness 0.2 conductor "
                        "0.2 0.4 1.4 3.6 2.6 1.9\nsphere m 1 0 0 0\n", "p.ray")
    assert scene.options.model == "physical" and scene.options.fresnel == "schlick"
    material = scene.objects[0].material
    assert material.roughness == 0.2 and material.conductor == ((0.2, 0.4, 1.4), (3.6, 2.6, 1.9))
    with pytest.raises(InputError, match="p.ray:1:.*roughness"):
        parse_scene("surface m roughness 0\nsphere m 1 0 0 0\n", "p.ray")
    from wgshade.formats.scene_text import scene_text

    again = parse_scene(scene_text(scene), "again.ray")
    assert again.objects[0].material == material and again.options == scene.options


def numpy_albedo(material, view_angle, roughness, steps=(256, 256), fresnel_model="exact"):
    """The same hemisphere integral by midpoints in numpy, from the numpy twin."""
    from wgshade.model.illumination import physical_term

    theta = (np.arange(steps[0]) + 0.5) / steps[0] * np.pi / 2
    phi = (np.arange(steps[1]) + 0.5) / steps[1] * 2 * np.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    to_light = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], -1)
    normals = np.broadcast_to([0.0, 0.0, 1.0], to_light.shape)
    a = np.radians(view_angle)
    views = np.broadcast_to([np.sin(a), 0.0, np.cos(a)], to_light.shape)
    term = physical_term(to_light[..., 2], normals, to_light, views,
                         np.broadcast_to(material.diffuse, to_light.shape),
                         replace(material, roughness=roughness), fresnel_model)
    cell = (np.pi / 2 / steps[0]) * (2 * np.pi / steps[1])
    return (term * np.sin(t)[..., None]).sum(axis=(0, 1)) * cell / np.pi


WHITE = Material(diffuse=(1.0, 1.0, 1.0), index=1.5)


@pytest.mark.parametrize("material", [WHITE, METAL], ids=["white dielectric", "metal"])
def test_directional_albedo_matches_numpy_quadrature(material):
    from wgshade.model.physical import directional_albedo

    angles, roughnesses = [0.0, 30.0, 60.0, 80.0], [0.15, 0.4, 1.0]
    albedo = directional_albedo(material, angles, roughnesses)
    for r, roughness in enumerate(roughnesses):
        for a, angle in enumerate(angles):
            expected = numpy_albedo(material, angle, roughness)
            assert albedo[r, a] == pytest.approx(expected, rel=5e-3), (angle, roughness)


def test_white_furnace_no_setting_reflects_more_than_it_receives():
    from wgshade.model.physical import directional_albedo

    angles = np.arange(0.0, 88.0, 4.0)
    roughnesses = [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0]
    for material in (WHITE, replace(WHITE, index=2.4), METAL):
        for fresnel_model in ("exact", "schlick"):
            albedo = directional_albedo(material, angles, roughnesses, fresnel_model)
            assert albedo.max() <= 1.0 + 1e-3, (material, fresnel_model, albedo.max())
            assert albedo.min() >= 0.0
    # a white dielectric seen head-on keeps most of the light: diffuse plus a 4% mirror
    assert 0.85 < directional_albedo(WHITE, [0.0], [0.3])[0, 0, 0] < 1.0


def test_the_notes_brass_has_physical_parameters_that_keep_its_highlights():
    """The yellow-highlighted brasses are metals whose Fresnel reflectance at normal
    incidence is the notes' specular colour; every brass's roughness is the Beckmann slope
    whose lobe its specpow matches (n = 2 / m^2 - 2)."""
    for name, material in BRASS.items():
        assert np.isclose(2.0 / material.roughness ** 2 - 2.0, material.specpow, rtol=2e-3)
        yellow = material.specular[2] < material.specular[0]
        assert (material.conductor is not None) == yellow, name
        if yellow:
            n, k = material.complex_index()
            np.testing.assert_allclose(fresnel(np.ones(1), n, k)[0], material.specular,
                                       atol=2e-4)
