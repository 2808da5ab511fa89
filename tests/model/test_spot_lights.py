"""Rayshade's spot lights: the numpy reference against the formula, rendered pixels against the
reference in every mode, and a scene against Rayshade 4.0's own picture of it."""

from __future__ import annotations

import math
import os
import warnings
from dataclasses import replace

import imageio.v3 as iio
import numpy as np
import pytest
from paths import RAYSHADE

from scenes import assert_matches, expected_pixels, hits_for, quad_scene
from wgshade.formats.rayfile import load_scene, parse_scene
from wgshade.model.illumination import light_vector
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light


def test_spot_factor_is_rayshades_formula():
    light = Light.spot((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), power=3.0, cone=(10.0, 30.0))
    angles = np.radians([0.0, 5.0, 10.0, 15.0, 20.0, 29.0, 31.0, 60.0])
    points = np.stack([4.0 * np.tan(angles), np.zeros_like(angles), np.zeros_like(angles)], 1)
    _, fatt = light_vector(points, light)
    cosine = np.cos(angles)
    low, high = math.cos(math.radians(30.0)), math.cos(math.radians(10.0))
    t = np.clip((cosine - low) / (high - low), 0.0, 1.0)
    np.testing.assert_allclose(fatt, cosine ** 3 * (3 - 2 * t) * t * t, atol=1e-12)
    assert fatt[0] == pytest.approx(1.0) and fatt[-1] == 0.0 and fatt[-2] == 0.0
    # no cone: cos^power alone, and nothing behind the light
    bare = Light.spot((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), power=2.0)
    _, fatt = light_vector(np.array([[4.0, 0.0, 0.0], [0.0, 0.0, 5.0]]), bare)
    np.testing.assert_allclose(fatt, [math.cos(math.pi / 4) ** 2, 0.0], atol=1e-12)


SPOTS = [Light.spot((0.3, -0.4, 1.6), (-0.2, 0.3, 0.0), (0.9, 0.8, 0.7), power=4.0,
                    cone=(12.0, 28.0)),
         Light.spot((-1.0, 0.8, 1.0), (0.5, -0.2, 0.0), (0.3, 0.4, 0.6), power=1.0,
                    attenuation="soft"),
         Light.point((0.4, 0.2, 1.2), (0.2, 0.2, 0.2))]


@pytest.mark.parametrize("mode", ["phong", "gouraud", "flat"])
def test_spot_lights_match_the_reference_in_every_mode(renderer, mode):
    scene = quad_scene(lights=SPOTS, size=112, mode=mode)
    hits = hits_for(scene)
    image = renderer.render(scene)
    mask = hits.interior() if mode == "flat" else hits.smooth_interior()
    assert_matches(image, expected_pixels(scene, hits, mode), mask)
    # the cone's edge crosses the quad: lit and unlit by the first spot both in the picture
    lit = expected_pixels(quad_scene(lights=SPOTS[:1], size=112, mode="phong"), hits, "phong")
    assert lit[mask].max() > 100 and lit[mask].min() < 30


def test_a_spot_scene_matches_rayshades_own_picture(renderer):
    """tests/rayshade/spot.png is Rayshade 4.0's picture of spot.ray (ray -S 1 -j). Rayshade
    samples pixel (i, j) one pixel to the upper left of wgshade's centre (i - 0.5 from the
    corner): the principal point moved by one pixel samples the very same rays."""
    scene = load_scene(os.path.join(RAYSHADE, "spot.ray"))
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    image = renderer.render(replace(scene, camera=camera))[..., :3].astype(int)
    rayshade = iio.imread(os.path.join(RAYSHADE, "spot.png")).astype(int)
    assert rayshade.max() > 150 and (rayshade.sum(axis=-1) > 200).mean() > 0.05
    # Rayshade truncates where wgshade rounds: within a level everywhere
    assert np.abs(image - rayshade).max() <= 1


def test_a_negative_spot_coefficient_draws_as_rayshade_draws_it(renderer):
    """Rayshade's spot.c raises the cosine to the coefficient whatever its sign: a negative one
    brightens away from the axis (spot_negative.png, Rayshade 4.0's picture, a ring brighter
    than its middle). It was refused."""
    scene = load_scene(os.path.join(RAYSHADE, "spot_negative.ray"))
    assert scene.lights[0].spot_power == -4.0
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    rayshade = iio.imread(os.path.join(RAYSHADE, "spot_negative.png")).astype(int)
    middle, ring = rayshade[height // 2, width // 2].sum(), rayshade[height // 2, 20].sum()
    assert ring > middle + 200   # brighter away from the axis
    for mode in ("phong", "trace"):
        image = renderer.render(replace(scene, camera=camera), mode=mode)[..., :3].astype(int)
        assert np.abs(image - rayshade).max() <= 1, mode
    # the reference's formula: cos^-4 off the axis, finite (and 0 behind the light)
    bare = Light.spot((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), power=-4.0)
    _, fatt = light_vector(np.array([[4.0, 0.0, 0.0], [1e9, 0.0, 0.0], [0.0, 0.0, 5.0]]), bare)
    assert fatt[0] == pytest.approx(math.cos(math.pi / 4) ** -4)
    assert np.isfinite(fatt[1]) and fatt[1] > 1e20 and fatt[2] == 0.0


def test_spot_statements_parse_as_rayshade_reads_them():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene = parse_scene("light 1 spot 0 0 5  0 0 0  3  10 25 noshadow\n"
                            "light 0.5 spot 1 0 5  1 0 0  2\nsphere 1 0 0 0")
    first, second = scene.lights
    assert first.spot_direction == pytest.approx((0.0, 0.0, -1.0))
    assert first.spot_power == 3.0 and first.spot_cone == (10.0, 25.0)
    assert not first.shadows and second.shadows and second.spot_cone is None
    with pytest.raises(InputError, match=r"s.ray:1:26: .*inner <= outer"):
        parse_scene("light 1 spot 0 0 5 0 0 0 3 30 10\nsphere 1 0 0 0", "s.ray")
    with pytest.raises(InputError, match=r"s.ray:1:26: .*target must differ"):
        parse_scene("light 1 spot 0 0 5 0 0 5 3\nsphere 1 0 0 0", "s.ray")
