"""Rendered pixels against the numpy reference, for every shading mode and model variant."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from scenes import PLASTIC, assert_matches, expected_pixels, hits_for, quad_scene, sphere_scene
from wgshade.gpu import techniques
from wgshade.model.illumination import to_pixels
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object


@pytest.mark.parametrize("specular", ["phong", "blinn"])
@pytest.mark.parametrize("power", ["exact", "approx", "table"])
@pytest.mark.parametrize("viewer", ["local", "infinite"])
def test_quad_phong_mode_matches_reference_per_pixel(renderer, specular, power, viewer):
    scene = quad_scene(specular=specular, power=power, viewer=viewer, mode="phong")
    hits = hits_for(scene)
    image = renderer.render(scene)
    assert_matches(image, expected_pixels(scene, hits, "phong"), hits.smooth_interior())


@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_a_needle_highlight_keeps_its_normals_exact_through_the_deferred_surface(renderer,
                                                                                 specular):
    """Deferred Phong keeps each pixel's normal in 32 bits (octahedral, 16 a coordinate,
    surface_texel.wgsl): at specular power 2000 a normal off by 5e-4, as 16-bit floats would
    put it, moves the highlight's pixels by several levels; within 1 level of the reference
    here. The highlight covers enough pixels to be seen, and is bright."""
    needle = replace(PLASTIC, specular=(1.0, 1.0, 1.0), specpow=2000.0)
    scene = sphere_scene(size=160, subdivisions=4, mode="phong", specular=specular,
                         lights=[Light.point((1.0, -3.0, 2.0))])
    scene = replace(scene, objects=[replace(scene.objects[0], material=needle)])
    hits = hits_for(scene)
    expected = expected_pixels(scene, hits, "phong")
    highlight = hits.smooth_interior() & (expected[..., 0] > 80)
    assert highlight.sum() >= 12 and expected[highlight].max() == 255
    assert_matches(renderer.render(scene), expected, hits.smooth_interior())


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong", "trace"])
def test_the_power_table_draws_cos_n_within_a_level_for_each_object_its_own(renderer, mode):
    """`power table` against the exact power's reference, on two spheres whose powers (3 and
    200) are far apart, so that reading the other object's row of the table shows."""
    sharp = replace(PLASTIC, specular=(0.9, 0.9, 0.9), specpow=200.0)
    dull = replace(PLASTIC, specular=(0.9, 0.9, 0.9), specpow=3.0)
    scene = sphere_scene(size=128, mode=mode)
    left, right = (Object(Mesh(scene.objects[0].mesh.vertices * 0.6 + offset,
                               scene.objects[0].mesh.faces), material)
                   for offset, material in (((-0.7, 0.0, 0.0), sharp), ((0.7, 0.0, 0.0), dull)))
    scene = replace(scene, objects=[left, right],
                    lights=[Light.directional((0.3, -1.0, 0.4))])
    tabled = renderer.render(scene, power="table").astype(int)
    exact = renderer.render(scene, power="exact").astype(int)
    swapped = renderer.render(replace(scene, objects=[replace(left, material=dull),
                                                      replace(right, material=sharp)]),
                              power="table").astype(int)
    assert np.abs(tabled - exact).max() <= 1
    assert np.abs(swapped - exact).max() > 40


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
def test_a_camera_or_scene_changed_in_place_is_drawn_as_changed(renderer, mode):
    """The renderer keeps the last frame's uniform while nothing it holds has changed: a
    camera's eye moved in place (a list's items), then the ambient light changed, on the very
    same objects, are each drawn anew, as the reference draws them."""
    scene = sphere_scene(mode=mode)
    scene.camera.eye = [0.0, -4.0, 1.0]
    before = renderer.render(scene)
    scene.camera.eye[0], scene.camera.eye[1], scene.camera.eye[2] = 0.6, -3.9, 1.2
    moved = renderer.render(scene)
    assert np.abs(moved.astype(int) - before.astype(int)).max() > 20
    hits = hits_for(scene)
    assert_matches(moved, expected_pixels(scene, hits, mode), hits.smooth_interior())
    scene.ambient = (0.5, 0.4, 0.3)
    assert_matches(renderer.render(scene), expected_pixels(scene, hits, mode),
                   hits.smooth_interior())


def test_specular_models_differ(renderer):
    """(R.V)^n and (N.H)^n give different pictures (the notes: alpha != beta)."""
    phong = renderer.render(quad_scene(mode="phong", specular="phong"))
    blinn = renderer.render(quad_scene(mode="phong", specular="blinn"))
    assert np.abs(phong.astype(int) - blinn.astype(int)).max() > 10


def test_flat_mode_gives_one_colour_per_face_evaluated_at_the_centroid(renderer):
    scene = quad_scene(mode="flat")
    hits = hits_for(scene)
    image = renderer.render(scene)
    interior = hits.interior(margin=1)
    assert_matches(image, expected_pixels(scene, hits, "flat"), interior, tolerance=0)
    for face in (0, 1):
        colours = np.unique(image[interior & (hits.face == face)][:, :3], axis=0)
        assert len(colours) == 1


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_sphere_matches_reference(renderer, mode):
    scene = sphere_scene(mode=mode)
    hits = hits_for(scene)
    image = renderer.render(scene)
    mask = hits.interior(1) if mode == "flat" else hits.smooth_interior(1)
    assert_matches(image, expected_pixels(scene, hits, mode), mask)


def test_gouraud_is_interpolated_vertex_colour_and_differs_from_phong(renderer):
    scene = sphere_scene(mode="gouraud")
    hits = hits_for(scene)
    gouraud = renderer.render(scene)
    phong_expected = expected_pixels(sphere_scene(mode="phong"), hits, "phong")
    mask = hits.smooth_interior(1)
    # The test can tell the two apart: the sphere is coarse enough that they differ.
    assert np.abs(gouraud[..., :3].astype(int) - phong_expected.astype(int))[mask].max() > 8


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
def test_screen_space_interpolation_matches_its_reference(renderer, mode):
    scene = quad_scene(mode=mode, interpolation="screen",
                       lights=[Light.point((-0.9, -0.9, 0.3))])
    # Distinct vertex normals make interpolation visible.
    mesh = scene.objects[0].mesh
    mesh.normals = np.array([[0.3, 0.2, 1.0], [-0.4, 0.3, 1.0], [0.2, -0.5, 1.0],
                             [0.0, 0.4, 1.0]], np.float32)
    mesh.normals /= np.linalg.norm(mesh.normals, axis=1, keepdims=True)
    hits = hits_for(scene)
    screen = renderer.render(scene)
    assert_matches(screen, expected_pixels(scene, hits, mode), hits.smooth_interior())
    perspective = renderer.render(scene, interpolation="perspective")
    assert np.abs(screen.astype(int) - perspective.astype(int)).max() >= 3


@pytest.mark.parametrize("preset", ["inverse-square", "soft", "inverse"])
def test_attenuation_presets_match_reference(renderer, preset):
    light = Light.point((0.2, 0.3, 1.6), (1.0, 1.0, 1.0), attenuation=preset)
    scene = quad_scene(lights=[light], mode="phong")
    hits = hits_for(scene)
    image = renderer.render(scene)
    assert_matches(image, expected_pixels(scene, hits, "phong"), hits.smooth_interior())
    unattenuated = renderer.render(quad_scene(lights=[Light.point((0.2, 0.3, 1.6))],
                                              mode="phong"))
    mask = hits.smooth_interior()
    assert image[mask][:, :3].astype(int).sum() < unattenuated[mask][:, :3].astype(int).sum()


def test_light_and_viewer_at_infinity_light_a_flat_face_evenly(renderer):
    """The notes: with light and viewer at infinity, N.L and R.V are constant over a face."""
    scene = quad_scene(lights=[Light.directional((-0.2, 1.5, 2.0))], viewer="infinite",
                       mode="phong")
    hits = hits_for(scene)
    image = renderer.render(scene)
    mask = hits.smooth_interior()
    assert_matches(image, expected_pixels(scene, hits, "phong"), mask)
    assert np.ptp(image[mask][:, :3].astype(int), axis=0).max() <= 1
    local = renderer.render(scene, viewer="local")
    assert np.ptp(local[mask][:, :3].astype(int), axis=0).max() > 5


# Per vertex (gouraud) 64 lights are unrolled and 80 a loop; per pixel (phong) 64 lights make
# 49 runs of one kind, a loop or a term each, and 80 make 65 runs, so one loop reads each kind.
@pytest.mark.parametrize("mode", ["phong", "gouraud"])
@pytest.mark.parametrize("count", [64, 80])
def test_many_coloured_lights(renderer, count, mode):
    rng = np.random.default_rng(7)
    lights = [Light.point(tuple(rng.uniform(-4, 4, 3) + (0, -3, 0)), tuple(rng.uniform(0, 0.04, 3)),
                          attenuation=("none", "soft")[k % 2])
              for k in range(count - 16)]
    lights += [Light.directional(tuple(rng.normal(size=3)), tuple(rng.uniform(0, 0.04, 3)))
               for _ in range(16)]
    scene = sphere_scene(lights=lights, mode=mode)
    hits = hits_for(scene)
    assert_matches(renderer.render(scene), expected_pixels(scene, hits, mode),
                   hits.smooth_interior())


def test_gamma_applies_to_output(renderer):
    scene = quad_scene(mode="phong", gamma=2.2)
    hits = hits_for(scene)
    assert_matches(renderer.render(scene), expected_pixels(scene, hits, "phong"),
                   hits.smooth_interior())


def test_back_of_an_open_face_is_lit_on_the_side_the_eye_sees(renderer):
    scene = quad_scene(mode="phong", lights=[Light.point((0.3, -0.2, -1.5))])
    scene.camera.eye = (0.3, -2.4, -2.2)
    hits = hits_for(scene)
    for mode in ("flat", "gouraud", "phong"):
        image = renderer.render(scene, mode=mode)
        mask = hits.interior(1) if mode == "flat" else hits.smooth_interior()
        expected = expected_pixels(scene, hits, mode)
        assert_matches(image, expected, mask)
        assert expected[mask].astype(int).sum(axis=-1).mean() > 60  # lit, not just ambient


def test_moving_the_light_reuses_the_uploaded_geometry(renderer):
    scene = sphere_scene(mode="phong")
    first = renderer.render(scene)
    geometry = renderer.geometry(scene)
    scene.lights[0] = Light.point((-2.0, -3.0, -1.0))
    second = renderer.render(scene)
    assert renderer.geometry(scene) is geometry
    hits = hits_for(scene)
    assert_matches(second, expected_pixels(scene, hits, "phong"), hits.smooth_interior())
    assert np.abs(first.astype(int) - second.astype(int)).max() > 50


def test_background_and_alpha(renderer):
    scene = quad_scene(mode="phong")
    scene.background = (0.2, 0.4, 0.6)
    hits = hits_for(scene)
    image = renderer.render(scene)
    miss = hits.smooth_interior() == False  # noqa: E712
    far = miss & (hits.face < 0)
    background = to_pixels(np.array(scene.background))
    assert (image[far][:, :3] == background).all()
    assert (image[..., 3] == 255).all()


def test_image_size_override_and_odd_sizes(renderer):
    scene = sphere_scene(mode="gouraud")
    for size in [(1, 1), (37, 11), (300, 7)]:
        image = renderer.render(scene, size=size)
        assert image.shape == (size[1], size[0], 4)
    one = renderer.render(scene, size=(1, 1))
    scene.camera = scene.camera.with_size(1, 1)
    hits = hits_for(scene)
    expected = expected_pixels(scene, hits, "gouraud")
    assert np.abs(one[..., :3].astype(int) - expected.astype(int)).max() <= 1


# Up to 8 materials one is picked by selects, beyond that by indexing (deferred_lighting.wgsl).
@pytest.mark.parametrize("count, index", [(2, 0), (2, 1), (10, 9)])
def test_each_object_is_lit_with_its_own_material(renderer, count, index):
    """Phong lights in the output pass, finding each pixel's material by its object's index."""
    scene = quad_scene(mode="phong")
    hits = hits_for(scene)
    expected = expected_pixels(scene, hits, "phong")
    out_of_view = Mesh(np.array([[50.0, 0, 0], [51, 0, 0], [50, 1, 0]]), np.array([[0, 1, 2]]))
    for _ in range(count - 1):
        scene.objects.insert(0, Object(out_of_view, Material(ambient=(1, 0, 0),
                                                             diffuse=(1, 0, 0), specular=(0, 0, 0))))
    scene.objects.insert(index, scene.objects.pop())
    assert len(scene.objects) == count and scene.objects[index].material is PLASTIC
    assert_matches(renderer.render(scene), expected, hits.smooth_interior())


def test_lighting_in_the_output_pass_equals_lighting_in_the_render_pass(renderer, monkeypatch):
    """Beyond MAX_DEFERRED_OBJECTS materials Phong lights each fragment in the render pass:
    the same picture, from the interpolated point rather than the one depth gives back."""
    scene = sphere_scene(mode="phong", size=128)
    card = Mesh(np.array([[-1.5, 0.5, -1], [1.5, 0.5, -1], [1.5, 0.5, 1.5], [-1.5, 0.5, 1.5]]),
                np.array([[0, 1, 2], [0, 2, 3]]))
    scene.objects.append(Object(card, Material(diffuse=(0.2, 0.6, 0.3), specpow=40.0)))
    for normalise in ("saturate", "frame"):   # `frame` lights into the colour target first
        deferred = renderer.render(scene, normalise=normalise)
        with monkeypatch.context() as patch:
            patch.setattr(techniques, "MAX_DEFERRED_OBJECTS", 1)
            forward = renderer.render(scene, normalise=normalise)
        assert len(np.unique(deferred[..., :3].reshape(-1, 3), axis=0)) > 1000
        assert np.abs(deferred.astype(int) - forward.astype(int)).max() <= 1


def test_a_frame_leaves_nothing_behind_for_the_next(renderer):
    """The surface target is not cleared between frames: background is told by depth."""
    from wgshade.renderer import Renderer

    near = sphere_scene(mode="phong")
    far = sphere_scene(mode="phong")
    far.camera.eye = (0.0, -12.0, 3.0)
    renderer.render(near)
    after = renderer.render(far)
    assert np.array_equal(after, Renderer(device=renderer.device).render(far))
    background = np.all(after[..., :3] == np.round(255 * np.array(far.background)), axis=-1)
    assert background.mean() > 0.5


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_constant_halfway_for_lights_and_viewer_at_infinity(renderer, mode):
    """Blinn with the viewer and the lights at infinity takes each light's H, computed once a
    frame (the notes' cheaper Phong shading): the same picture as H at every point."""
    lights = [Light.directional((1.0, -1.0, 1.2), (0.7, 0.6, 0.5)),
              Light.directional((-1.0, -0.3, 0.4), (0.2, 0.3, 0.5))]
    scene = sphere_scene(lights, mode=mode, specular="blinn", viewer="infinite")
    hits = hits_for(scene)
    image = renderer.render(scene)
    mask = hits.interior(1) if mode == "flat" else hits.smooth_interior(1)
    expected = expected_pixels(scene, hits, mode)
    assert_matches(image, expected, mask)
    assert expected[mask].max() > 150   # the highlights are there
