"""Scenes written in the scene language read back to the same pictures."""

from __future__ import annotations

import os
import re
import warnings
from dataclasses import replace

import numpy as np
import pytest
from paths import RAYSHADE, SCENES

from wgshade.formats.rayfile import load_scene, parse_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.formats.scene_text import scene_text
from wgshade.scene.lights import Light
from wgshade.scene.objects import Scene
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


ROUND_TRIP_SCENES = sorted(
    [os.path.join(SCENES, name) for name in os.listdir(SCENES) if name.endswith(".ray")]
    + [os.path.join(RAYSHADE, name) for name in os.listdir(RAYSHADE) if name.endswith(".ray")
       # (the language holds neither a colour map nor cloud's ray space apart from its point's:
       # the text says so, test_what_the_language_cannot_hold_is_named_in_a_comment)
       and name not in ("mount.ray", "cloud.ray")])
MODES = ("wireframe", "flat", "gouraud", "phong", "trace")


def small(scene: Scene) -> Scene:
    """The scene at about 48 pixels across (its aspect kept), for pictures in every mode."""
    camera = scene.camera
    width = 48
    height = max(1, round(width * camera.height / camera.width))
    return replace(scene, camera=camera.with_size(width, height))


POLYGONS_LEFT_OUT = "polygons (written as their triangles)"
MAPPED_LEFT_OUT = "mapped textures (stripe and image)"


def as_written(scene: Scene, text: str) -> Scene:
    """The scene as its text says it holds it: the objects whose polygons it names as not
    written (the language's `triangles` block has none) as their triangles, those whose
    mapped textures it names without them."""
    def named(what: str) -> set[int]:
        return {int(index) for index in re.findall(
            rf"/\* object (\d+) [^*]*not written: [^*]*{re.escape(what)}", text)}

    polygons, mapped = named(POLYGONS_LEFT_OUT), named(MAPPED_LEFT_OUT)
    objects = [replace(obj, mesh=replace(obj.mesh, face_polygon=None, quads=None))
               if index in polygons else obj for index, obj in enumerate(scene.objects)]
    return replace(scene, objects=[
        replace(obj, material=replace(obj.material, textures=tuple(
            texture for texture in obj.material.textures if texture.mapping is None)))
        if index in mapped else obj for index, obj in enumerate(objects)])


@pytest.mark.parametrize("path", ROUND_TRIP_SCENES, ids=lambda path: os.path.relpath(
    path, os.path.dirname(SCENES)))
def test_every_scene_written_back_draws_the_same_pictures_in_every_mode(renderer, path):
    """Every scene of scenes/ and tests/rayshade/, written back as text and read again: the
    same pixels in every mode (radiosity scenes with their radiosity, but in the wire frame,
    which draws none), the same CSG solids. What the text names as not written (here the
    polygons of meshes of several, which the wire frame draws without their diagonals) is
    the one difference: the scene is compared as the text holds it."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = small(load_scene(path))
        text = scene_text(scene, os.path.basename(path))
        written = as_written(scene, text)
        left_out = re.findall(r"not written: ([^*]*) \*/", text)
        assert text.count("not written") == len(left_out) and all(
            item in (POLYGONS_LEFT_OUT, MAPPED_LEFT_OUT)
            for items in left_out for item in items.split(", "))
        again = parse_scene(text, "written.ray")
        assert len(again.objects) == len(scene.objects) and again.solids == scene.solids
        assert [obj.material for obj in again.objects] == [obj.material
                                                           for obj in written.objects]
        for before, after in zip(written.objects, again.objects):   # no polygon lost unsaid
            polygons = [None if mesh.face_polygon is None or len(np.unique(mesh.face_polygon))
                        == len(mesh.faces) else mesh.face_polygon
                        for mesh in (before.mesh, after.mesh)]
            assert (polygons[0] is None and polygons[1] is None) or np.array_equal(*polygons)
        for mode in MODES:
            radiosity = scene.options.radiosity and mode != "wireframe"
            first, second = (renderer.render(drawn, mode=mode, radiosity=radiosity)
                             for drawn in (written, again))
            assert np.array_equal(first, second), (mode, int(np.sum(np.any(first != second,
                                                                              axis=-1))))


def test_the_apis_materials_read_back_with_translucency_body_and_a_zero_specpow(renderer):
    """Every property of a material built in Python reads back: translucency and `body`
    without transparency, a roughness, and the API's specpow 0 (cos^0: the whole specular
    colour where lit), which a file's specpow 0 (no highlight, as Rayshade) would lose: it
    is written as Rayshade's least, 1e-5. The same pictures in every shaded mode (with
    cos^1e-5 for cos^0, within a level where the highlight rounds the other way), the
    highlight there."""
    from scenes import sphere_scene
    from wgshade.formats.rayshade.language import RAYSHADE_EPSILON
    from wgshade.scene.materials import Material

    lit_behind = [Light.point((0.5, 4.0, 0.8), (0.9, 0.8, 0.7)), Light.point((2.0, -3.0, 3.0))]
    materials = [
        Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.5, 0.4, 0.3), specular=(0.3, 0.2, 0.1),
                 specpow=0.0, translucency=0.6, translucent=(0.2, 0.5, 0.4), stexp=3.0,
                 body=(0.9, 0.5, 0.2), roughness=0.2, name="frosted"),
        Material(specular=(0.0, 0.0, 0.0), specpow=0.0, name="dull")]
    for material in materials:
        base = sphere_scene(lights=lit_behind, size=48)
        scene = replace(base, objects=[replace(base.objects[0], material=material)])
        again = parse_scene(scene_text(scene), "written.ray")
        read = again.objects[0].material
        expected = material if max(material.specular) == 0.0 else replace(
            material, specpow=RAYSHADE_EPSILON)
        assert read == expected
        for mode in ("flat", "gouraud", "phong", "trace"):
            first, second = (renderer.render(drawn, mode=mode).astype(int)
                             for drawn in (scene, again))
            if read == material:
                assert np.array_equal(first, second), mode
            else:
                assert np.abs(first - second).max() <= 1, mode
    # the highlight of cos^0 is drawn: without its specular colour the sphere is darker
    dull = replace(scene, objects=[replace(scene.objects[0], material=replace(
        materials[0], specular=(0.0, 0.0, 0.0)))])
    shiny = replace(scene, objects=[replace(scene.objects[0], material=materials[0])])
    assert (renderer.render(shiny).astype(int) - renderer.render(dull)).max() > 20


def test_what_the_language_cannot_hold_is_named_in_a_comment():
    from wgshade.geometry.primitives import icosphere
    from wgshade.scene.objects import Object

    scene = Scene(objects=[Object(icosphere(1), cull=False)],
                  lights=[Light.spot((0, -3, 3), (0, 0, 0), attenuation=(1.0, 0.5, 0.0))],
                  options=RenderOptions(radiosity=True, residual=1e-4, elements=4,
                                        line_width=2.5))
    text = scene_text(scene)
    assert "/* object 0 (icosphere(1)): not written: cull False */" in text
    assert "not written: its attenuation 1.0 0.5 0.0" in text
    assert "residual 0.0001" in text and "elements 4" in text and "line_width 2.5" in text
    again = parse_scene(text, "written.ray")
    assert again.options.radiosity and len(again.lights) == 1


def test_an_area_light_is_written_back_as_one(renderer):
    """An area light's cells, written back as its one `area` statement: the same lights read
    again, and (each sample moving them over their cells) the same soft shadows."""
    text = ("eyep 0 -6 5 lookp 0 0 0 screen 64 48 sample 3\n"
            "light 0.6 area -1 2 8  3 2 8 4  -1 5 8 3 noshadow\nlight 0.3 area 0 0 6  1 0 6 2"
            "  0 1 6 2\nsphere 1 0 0 1\nplane 0 0 0  0 0 1\n")
    scene = parse_scene(text, "area.ray", mode="trace")
    written = scene_text(scene)
    lights = [line for line in written.splitlines() if line.startswith("light")]
    assert sum(" area " in line for line in lights) == 2
    assert not any(" point " in line for line in lights)
    again = parse_scene(written, "written.ray", mode="trace")
    assert len(again.lights) == len(scene.lights) == 16
    for before, after in zip(scene.lights, again.lights):
        assert np.allclose(before.position, after.position) and before.cell == after.cell
        assert np.allclose(before.colour, after.colour) and before.shadows == after.shadows
    assert np.array_equal(renderer.render(scene, mode="trace"),
                          renderer.render(again, mode="trace"))


def test_mount_and_clouds_ray_space_are_named_as_not_written():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for name, words in (("mount", "colour maps, mount textures"),
                            ("cloud", "cloud's ray space")):
            text = scene_text(load_scene(os.path.join(RAYSHADE, f"{name}.ray")))
            assert words in text
            parse_scene(text, "written.ray")   # (what is written reads back)
