"""Rayshade's extended and area lights in the trace mode: soft shadows from several samples a
pixel. The k-th sample's shadow rays aim at the k-th cell of an extended light's square across
the way to it (extended.c), and move each of an area light's point lights to its point of its
cell (lightdef.c's jittered lights); the picture is the mean of the samples' pictures. Checked
against numpy: the same samples, each floor point's rays to the same light points tested
against the exact sphere."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest
from shapes_reference import shape_distances

from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.model.illumination import illuminate, to_pixels, view_vectors
from wgshade.renderer import LENS_SEED, sample_offsets

FLOOR_SCENE = """eyep 0 -0.01 9  lookp 0 0 0  up 0 1 0  fov 40  screen 96 96
background 0 0 0
surface ball ambient 0 0 0 diffuse 0 0 0 specular 0 0 0
surface floor ambient 0 0 0 diffuse 0.9 0.9 0.9 specular 0 0 0
sphere ball 0.8 0 0 1.4
plane floor 0 0 0  0 0 1
{light}
sample {samples} nojitter
"""


def _aim_axes(towards: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """trace.wgsl's shadow_aim: two unit axes across each unit way to the light."""
    helper = np.where(np.abs(towards[:, :1]) > 0.9, [[0.0, 1.0, 0.0]], [[1.0, 0.0, 0.0]])
    across = np.cross(towards, helper)
    across /= np.linalg.norm(across, axis=-1, keepdims=True)
    return across, np.cross(towards, across)


def _expected(scene, samples: int, light_points, lights_at=None
              ) -> tuple[np.ndarray, np.ndarray]:
    """The floor's pixels by numpy: for each sample, each pixel's floor point (the sample's
    camera), lit by the model (the sample's lights, `lights_at(lens)`) where the ray to that
    sample's light point clears the sphere; the 8-bit pictures averaged. And where the floor
    fills the pixel in every sample."""
    floor, ball = scene.objects[1].mesh.shape, scene.objects[0].mesh.shape
    total = np.zeros((scene.camera.height, scene.camera.width, 3))
    on_floor = np.ones((scene.camera.height, scene.camera.width), bool)
    cx, cy = (scene.camera.width - 1) / 2.0, (scene.camera.height - 1) / 2.0
    offsets = sample_offsets(samples, False)
    lenses = [(2 * x, 2 * y) for x, y in sample_offsets(samples, False, LENS_SEED)]
    for (dx, dy), lens in zip(offsets, lenses):
        camera = replace(scene.camera, principal=(cx - dx, cy - dy))
        origin, directions = camera.pixel_rays()
        rays = directions.reshape(-1, 3)
        starts = np.broadcast_to(np.asarray(origin, float), rays.shape)
        t = shape_distances(floor, starts, rays)
        on_floor &= (np.isfinite(t) & ~(shape_distances(ball, starts, rays) < t)).reshape(
            on_floor.shape)
        points = starts + rays * np.where(np.isfinite(t), t, 0.0)[:, None]
        lights = scene.lights if lights_at is None else lights_at(lens)
        visible = []
        for light in lights:
            target = light_points(light, points, lens)
            way = target - points
            reach = np.linalg.norm(way, axis=-1)
            blocked = shape_distances(ball, points, way / reach[:, None]) < reach
            visible.append((~blocked).astype(float))
        normals = np.tile([0.0, 0.0, 1.0], (len(points), 1))
        shaded = illuminate(points, normals, view_vectors(points, camera, scene.options.viewer),
                            scene.objects[1].material, lights, scene.ambient,
                            visibility=visible)
        total += to_pixels(shaded).reshape(total.shape).astype(float)
    return np.floor(total / len(offsets) + 0.5), on_floor


def _compare(renderer, scene, samples, light_points, lights_at=None
             ) -> tuple[np.ndarray, np.ndarray]:
    expected, on_floor = _expected(scene, samples, light_points, lights_at)
    traced = renderer.render(scene, mode="trace")[..., :3].astype(float)
    off = np.abs(traced - expected).max(axis=-1)[on_floor]
    soft = ((expected[..., 0] > 10) & (expected[..., 0] < expected[..., 0].max() - 10))[on_floor]
    return off, soft


def test_an_extended_lights_shadow_is_the_mean_of_its_samples_shadows(renderer):
    def light_points(light, points, lens):
        towards = np.asarray(light.position) - points
        towards /= np.linalg.norm(towards, axis=-1, keepdims=True)
        across, up = _aim_axes(towards)
        return np.asarray(light.position) + light.radius * (lens[0] * across + lens[1] * up)

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scene = parse_scene(FLOOR_SCENE.format(light="light 1 extended 1.2 0.5 0.3 6",
                                               samples=5), "soft.ray", mode="trace")
    off, soft = _compare(renderer, scene, 5, light_points)
    assert soft.sum() > 300, soft.sum()   # a penumbra, many pixels wide
    assert np.percentile(off, 99) <= 1 and (off > 8).mean() < 0.005, (off.max(),
                                                                      (off > 1).sum())


def test_an_area_lights_cells_are_sampled_over_their_parallelograms(renderer):
    text = FLOOR_SCENE.format(light="light 1 area -1 -1 6  1.5 -1 6 2  -1 1.5 6 2", samples=4)
    scene = parse_scene(text, "area.ray", mode="trace")
    assert len(scene.lights) == 4 and np.allclose(sum(np.asarray(light.colour)
                                                      for light in scene.lights), 1.0)
    def lights_at(lens):   # each cell's light moved to the sample's point of its cell
        return [replace(light, position=tuple(np.add(
            light.position, 0.5 * lens[0] * np.asarray(light.cell[0])
            + 0.5 * lens[1] * np.asarray(light.cell[1])))) for light in scene.lights]

    def light_points(light, points, lens):
        return np.broadcast_to(np.asarray(light.position), points.shape)

    off, soft = _compare(renderer, scene, 4, light_points, lights_at)
    assert soft.sum() > 300, soft.sum()
    assert np.percentile(off, 99) <= 1 and (off > 8).mean() < 0.005, (off.max(),
                                                                      (off > 1).sum())


def test_with_one_sample_an_extended_light_is_its_centre_and_said(renderer):
    with pytest.warns(SceneFileWarning, match="extended light"):
        scene = parse_scene(FLOOR_SCENE.format(light="light 1 extended 1.2 0.5 0.3 6",
                                               samples=1), "soft.ray", mode="trace")
    point = replace(scene, lights=[replace(scene.lights[0], radius=0.0)])
    assert np.array_equal(renderer.render(scene, mode="trace"),
                          renderer.render(point, mode="trace"))
