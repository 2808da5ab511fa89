"""Scenes written in the scene language read back to the same pictures."""

from __future__ import annotations

import os
import warnings
from dataclasses import replace

import numpy as np
import pytest
from paths import SCENES

from wgshade.formats.rayfile import load_scene, parse_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.formats.scene_text import scene_text
from wgshade.scene.lights import Light
from wgshade.scene.options import RenderOptions


@pytest.mark.parametrize("name, modes", [
    ("several_lights", ("flat", "gouraud", "phong")),
    ("glass_spheres", ("phong", "trace")),
    ("p0_triangle", ("gouraud",)),
])
def test_a_written_scene_reads_back_to_the_same_pictures(renderer, name, modes):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        scene = load_scene(os.path.join(SCENES, f"{name}.ray"))
        scene = replace(scene, camera=scene.camera.with_size(80, 60),
                        options=replace(scene.options, gamma=1.4, specular="blinn",
                                        normalise="clamp", samples=2),
                        lights=scene.lights + [
                            Light.spot((1.0, -4.0, 3.0), (0.0, 0.0, 0.0), (0.3, 0.2, 0.1),
                                       3.0, (10.0, 30.0)),
                            replace(Light.point((0.0, -3.0, 2.0), (0.2, 0.2, 0.2),
                                                attenuation=(0.5, 0.2, 0.05)), shadows=False)])
        text = scene_text(scene, name)
        again = parse_scene(text, f"{name}-written.ray")
    assert again.options == scene.options
    # (a spot's axis, normalised again from its target, may move by an ulp)
    assert [replace(light, spot_direction=None) for light in again.lights] == \
        [replace(light, spot_direction=None) for light in scene.lights]
    assert np.allclose([light.spot_direction or (0, 0, 0) for light in again.lights],
                       [light.spot_direction or (0, 0, 0) for light in scene.lights],
                       rtol=0, atol=1e-15)
    assert again.camera == scene.camera and again.ambient == scene.ambient
    assert [obj.material for obj in again.objects] == [obj.material for obj in scene.objects]
    for mode in modes:
        first = renderer.render(scene, mode=mode).astype(int)
        second = renderer.render(again, mode=mode).astype(int)
        assert np.abs(first - second).max() <= 1, mode
        assert first.std() > 1


def test_gamma_statement(tmp_path):
    scene = parse_scene("gamma 2.2\nsphere 1 0 0 0\n", "g.ray")
    assert scene.options.gamma == 2.2
    assert scene_text(replace(scene, options=RenderOptions())).count("gamma") == 0


def test_emit_and_radiosity_statements_read_and_write_back():
    scene = parse_scene("radiosity 0.25\nsurface lamp emit 2 1.5 0.5 diffuse 0.5 0.5 0.5\n"
                        "poly lamp 0 0 0 1 0 0 1 1 0 0 1 0\n", "r.ray")
    assert scene.options.radiosity and scene.options.patch_size == 0.25
    assert scene.objects[0].material.emit == (2.0, 1.5, 0.5)
    assert scene.lights == []       # lit by its emitter: no default light
    again = parse_scene(scene_text(scene), "r-written.ray")
    assert again.options == scene.options
    assert again.objects[0].material == scene.objects[0].material
    plain = parse_scene("sphere 1 0 0 0\n", "p.ray")
    assert not plain.options.radiosity and len(plain.lights) == 1
