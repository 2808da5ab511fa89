"""The notes' ways of keeping several lights in range, against the numpy reference."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from scenes import assert_matches, expected_intensity, hits_for, sphere_scene
from wgshade.geometry.primitives import icosphere
from wgshade.model.illumination import normalise_intensity, to_pixels
from wgshade.renderer import Renderer
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.options import RenderOptions

COLOURS = [(1.6, 0.9, 0.5), (0.4, 1.5, 0.7), (0.6, 0.5, 1.8), (1.2, 1.2, 0.3),
           (0.9, 0.3, 1.1), (0.3, 1.0, 1.0), (1.4, 0.4, 0.4), (0.7, 0.7, 1.4)]
POSITIONS = [(2.0, -3.0, 3.0), (-2.5, -3.0, 1.0), (0.5, -3.5, -2.0), (3.0, -1.0, -0.5),
             (-1.0, -2.0, 3.5), (0.0, -4.0, 0.0), (-3.0, -1.5, -2.0), (1.5, -2.0, 0.5)]


def overexposed(count: int, **options: object) -> Scene:
    lights = [Light.point(POSITIONS[i], COLOURS[i]) for i in range(count)]
    return sphere_scene(lights=lights, subdivisions=3, **options)


def reference(scene: Scene, hits, mode: str) -> np.ndarray:
    linear = expected_intensity(scene, hits, mode)
    divisor = linear[hits.face >= 0].max() if scene.options.normalise in ("frame",
                                                                          "sequence") else 1.0
    return to_pixels(normalise_intensity(linear, scene.options.normalise, divisor),
                     scene.options.gamma)


@pytest.mark.parametrize("normalise", ["saturate", "clamp", "max", "frame"])
@pytest.mark.parametrize("count", [1, 2, 3, 8])
def test_each_mode_matches_reference(renderer, normalise, count):
    scene = overexposed(count, mode="phong", normalise=normalise)
    hits = hits_for(scene)
    linear = expected_intensity(scene, hits, "phong")
    if normalise in ("saturate", "max", "frame"):
        assert linear[hits.face >= 0].max() > 1.2, "the scene must overexpose"
    assert_matches(renderer.render(scene), reference(scene, hits, "phong"),
                   hits.smooth_interior())


@pytest.mark.parametrize("mode", ["flat", "gouraud"])
@pytest.mark.parametrize("normalise", ["clamp", "max", "frame"])
def test_every_shading_mode_normalises(renderer, mode, normalise):
    scene = overexposed(3, mode=mode, normalise=normalise)
    hits = hits_for(scene)
    mask = hits.interior(1) if mode == "flat" else hits.smooth_interior(1)
    assert_matches(renderer.render(scene), reference(scene, hits, mode), mask)


def test_max_keeps_the_ratios_between_channels(renderer):
    scene = overexposed(3, mode="phong", normalise="max")
    hits = hits_for(scene)
    linear = expected_intensity(scene, hits, "phong")
    image = renderer.render(scene)[..., :3].astype(float)
    largest = linear.max(axis=-1)
    hot = hits.smooth_interior() & (largest > 1.2)
    assert hot.sum() > 50
    assert (image[hot].max(axis=-1) == 255).all()
    scaled = 255.0 * linear[hot] / largest[hot][:, None]
    assert np.abs(image[hot] - scaled).max() <= 1.0
    # Saturating instead bleaches those pixels: their channel ratios are lost.
    saturated = renderer.render(scene, normalise="saturate")[..., :3].astype(float)
    assert np.abs(saturated[hot] - scaled).max() > 20


def test_clamp_keeps_each_light_within_its_share(renderer):
    scene = overexposed(3, mode="phong", normalise="clamp")
    scene.ambient = (0.0, 0.0, 0.0)
    hits = hits_for(scene)
    linear = expected_intensity(scene, hits, "phong")
    mask = hits.smooth_interior()
    assert linear[mask].max() <= 1.0 + 1e-9  # three lights at most 1/3 each
    clamped = renderer.render(scene)
    assert_matches(clamped, to_pixels(linear), mask)
    saturated = renderer.render(scene, normalise="saturate")
    clipped = mask[..., None] & (saturated[..., :3] == 255)
    assert clipped.sum() > 20            # plain saturation clips these channels
    assert (clamped[..., :3][clipped] < 255).mean() > 0.9   # the per-light clamp does not


def test_frame_puts_the_brightest_channel_at_255(renderer):
    for count in (1, 3):
        image = renderer.render(overexposed(count, mode="phong", normalise="frame"))
        assert image[..., :3].max() == 255
    dim = overexposed(1, mode="phong", normalise="frame")
    dim.lights = [Light.point(POSITIONS[0], (0.2, 0.1, 0.05))]
    assert renderer.render(dim)[..., :3].max() == 255  # a dim picture is brightened too


def test_tiled_frame_normalisation_equals_the_untiled_picture():
    whole = Renderer()
    tiled = Renderer(device=whole.device, tile_side=40)
    assert len(tiled.tiles(96, 96)) == 9
    for mode, normalise in (("phong", "saturate"), ("gouraud", "frame")):
        scene = overexposed(3, mode=mode, normalise=normalise)
        assert np.array_equal(whole.render(scene), tiled.render(scene))
    # Phong lights the point that a pixel's depth gives back, and the rasteriser interpolates
    # depth across a tile in its own (scaled) screen space: the last bits of the brightest
    # pixel, and so of the divisor, may differ, which moves a few pixels by one level.
    scene = overexposed(3, mode="phong", normalise="frame")
    difference = np.abs(whole.render(scene).astype(int) - tiled.render(scene).astype(int))
    assert difference.max() <= 1 and (difference > 0).mean() < 0.01


def _animation(frames: int = 24) -> list[Scene]:
    """A light circles a sphere; a card beside it faces away from that light, so only a
    fixed light at infinity ever reaches it."""
    card = Mesh(np.array([[1.6, 0.2, -1.0], [2.8, 1.4, -1.0], [2.8, 1.4, 1.0], [1.6, 0.2, 1.0]]),
                np.array([[0, 1, 2], [0, 2, 3]]))
    sphere = icosphere(3, radius=1.0, centre=(-1.2, 0.0, 0.0))
    scenes = []
    for step in range(frames):
        angle = 2.0 * np.pi * step / frames
        mover = Light.point((-1.2 + 0.5 * np.cos(angle), -2.0, 1.8 * np.sin(angle)),
                            (3.0, 2.5, 2.0), attenuation="inverse")
        scenes.append(Scene(
            objects=[Object(sphere, Material(specpow=20.0)),
                     Object(card, Material(diffuse=(0.5, 0.5, 0.5), specular=(0, 0, 0)))],
            lights=[mover, Light.directional((1.0, -1.0, 0.2), (0.6, 0.6, 0.6))],
            camera=Camera(eye=(0.0, -9.0, 0.0), fov=40.0, width=96, height=96),
            options=RenderOptions(mode="phong")))
    return scenes


def test_sequence_holds_still_what_frame_normalisation_makes_pulse(renderer):
    scenes = _animation()
    # The card's pixels: hit by the card in every frame, away from its edges.
    from reference import raycast

    card = scenes[0].objects[1].mesh
    hits = raycast(scenes[0].camera, card.vertices, card.faces)
    region = hits.smooth_interior(2)
    assert region.sum() > 40
    mover = [scene.lights[0].position for scene in scenes]
    normal = np.array([1.0, -1.0, 0.0]) / np.sqrt(2.0)
    assert all(np.dot(np.subtract(p, (2.2, 0.8, 0.0)), normal) < 0 for p in mover)

    per_frame = np.stack(list(renderer.frames(scenes, normalise="frame")))
    sequence = np.stack(list(renderer.frames(scenes, normalise="sequence")))
    assert per_frame.shape == sequence.shape == (24, 96, 96, 4)
    frame_values = per_frame[:, region, :3].astype(int)
    sequence_values = sequence[:, region, :3].astype(int)
    assert np.ptp(frame_values, axis=0).max() >= 3      # frame: the card pulses
    assert np.ptp(sequence_values, axis=0).max() == 0   # sequence: it holds still
    # And the sequence is divided by the largest value over all its frames.
    assert sequence[..., :3].max() == 255
    assert (per_frame[..., :3].reshape(24, -1).max(axis=1) == 255).all()


@pytest.mark.parametrize("normalise", ["saturate", "clamp", "max", "sequence"])
def test_sequence_peak_is_the_largest_linear_channel_whatever_the_scenes_normalisation(
        renderer, normalise):
    """sequence_peak gave 0.0 for scenes saturated (their own normalisation): it is the divisor
    that normalise="sequence" gives them, the reference's largest linear channel."""
    scene = overexposed(3, mode="phong", normalise=normalise)
    hits = hits_for(scene)
    as_sequence = replace(scene, options=replace(scene.options, normalise="sequence"))
    expected = expected_intensity(as_sequence, hits, "phong")[hits.face >= 0].max()
    assert renderer.sequence_peak([scene]) == pytest.approx(expected, rel=2e-3)


def test_a_peak_given_must_be_a_finite_number_of_at_least_0(renderer):
    from wgshade.scene.errors import InputError

    scene = overexposed(2, mode="phong")
    for peak in (-1.0, float("nan"), float("inf")):
        with pytest.raises(InputError, match="peak"):
            renderer.render(scene, normalise="sequence", peak=peak)
