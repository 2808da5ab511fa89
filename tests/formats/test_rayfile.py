"""The scene language: each construct, each error class, and a rendered sphere against an
analytic ray cast of the true sphere."""

from __future__ import annotations

import os
import warnings

import numpy as np
import pytest
from paths import RAYSHADE, SCENES

from wgshade.formats.rayfile import load_scene, parse_scene
from wgshade.formats.rayshade.language import Tessellation
from wgshade.formats.rayshade.tokens import ParseError, SceneFileWarning
from wgshade.model.illumination import illuminate, to_pixels, view_vectors
from wgshade.scene.errors import InputError
from wgshade.scene.materials import BRASS

NOTES_BLOCK = """surface abrass
ambient 0.17 0.10 0.01
diffuse 0.45 0.29 0.04
specular .9 .9 0.2
specpow 35
reflect 0.1
"""


def test_the_notes_surface_block_parses_verbatim():
    scene = parse_scene(NOTES_BLOCK + "sphere abrass 1 0 0 0\n")
    material = scene.objects[0].material
    assert material.ambient == (0.17, 0.10, 0.01)
    assert material.diffuse == (0.45, 0.29, 0.04)
    assert material.specular == (0.9, 0.9, 0.2)
    assert material.specpow == 35 and material.reflect == 0.1


def test_brass_scene_file_holds_the_five_surfaces():
    scene = load_scene(os.path.join(SCENES, "brass.ray"))
    by_name = {obj.material.name: obj.material for obj in scene.objects}
    for name, material in BRASS.items():
        assert by_name[name] == material


def test_camera_lights_and_defaults():
    scene = parse_scene("eyep 1 2 3 lookp 0 0 1 up 0 1 0 fov 50 30 screen 64 48 "
                        "background .1 .2 .3 light 0.5 ambient light 1 .5 .25 point 1 1 1 "
                        "attenuate 0 0 1 light 2 directional 0 0 1 sphere 1 0 0 0")
    camera = scene.camera
    assert (camera.eye, camera.look, camera.up) == ((1, 2, 3), (0, 0, 1), (0, 1, 0))
    assert (camera.fov, camera.vfov, camera.width, camera.height) == (50, 30, 64, 48)
    assert scene.background == (.1, .2, .3) and scene.ambient == (.5, .5, .5)
    point, sun = scene.lights
    assert point.colour == (1, .5, .25) and point.attenuation == (0, 0, 1)
    assert sun.direction == (0, 0, 1) and sun.colour == (2, 2, 2)
    empty = parse_scene("sphere 1 0 0 0")
    assert empty.camera.eye == (0, -10, 0) and empty.camera.fov == 45
    assert empty.camera.vertical_fov == 45  # 45 * 512 / 512, Rayshade's linear rule
    assert empty.lights[0].direction == pytest.approx(tuple(np.array([1, -1, 1]) / np.sqrt(3)))


def test_expressions_defines_and_comments():
    scene = parse_scene("""
        /* a comment
           over lines */
        # a line comment
        #define R 2
        define OFFSET (1 + 2 * 3 - 4 / 2)
        sphere R OFFSET (2 ^ 3) (-OFFSET % 4)
    """)
    vertices = scene.objects[0].mesh.vertices
    centre = (vertices.max(axis=0) + vertices.min(axis=0)) / 2
    np.testing.assert_allclose(centre, [5, 8, -1], atol=1e-5)
    np.testing.assert_allclose(np.ptp(vertices, axis=0), [4, 4, 4], atol=1e-5)


def test_primitives_and_transforms():
    scene = parse_scene("""
        box 0 0 0 1 1 1 translate 2 0 0
        cylinder 1 0 0 0 0 0 2
        cone 1 0 0 0 0.5 0 0 1
        disc 1 0 0 0 0 0 1
        torus 2 0.5 0 0 0 0 0 1
        poly 0 0 0 1 0 0 1 1 0 0 1 0
        triangle 0 0 0 1 0 0 0 1 0
        triangle 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1
        sphere 1 0 0 0 scale 2 1 1 rotate 0 0 1 90
        plane 0 0 -1 0 0 1
    """)
    assert len(scene.objects) == 10
    box = scene.objects[0].mesh.vertices
    np.testing.assert_allclose(box.min(axis=0), [2, 0, 0], atol=1e-6)
    sphere = scene.objects[8].mesh.vertices
    np.testing.assert_allclose(np.ptp(sphere, axis=0), [2, 4, 2], atol=1e-5)  # x2 then turned
    torus_normals = scene.objects[4].mesh.normals
    np.testing.assert_allclose(np.linalg.norm(torus_normals, axis=1), 1, atol=1e-5)
    assert np.ptp(scene.objects[9].mesh.vertices[:, 0]) > 1000  # the plane fills the view


def test_triangleuv_keeps_each_corners_normal_and_uv():
    """triangleuv V1 N1 UV1 V2 N2 UV2 V3 N3 UV3 (yacc.y): a Phong triangle with its uvs."""
    scene = parse_scene("""
        triangleuv 0 0 0  0 0 2  0.1 0.2
                   1 0 0  0 0 1  0.9 0.2
                   0 1 0  0 0 1  0.1 0.8 translate 0 0 1
    """)
    mesh = scene.objects[0].mesh
    np.testing.assert_allclose(mesh.vertices, [[0, 0, 1], [1, 0, 1], [0, 1, 1]])
    np.testing.assert_allclose(mesh.normals, [[0, 0, 1]] * 3, atol=1e-12)
    np.testing.assert_allclose(mesh.uvs, [[0.1, 0.2], [0.9, 0.2], [0.1, 0.8]])
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2]])


def test_named_objects_lists_and_surface_inheritance():
    scene = parse_scene("""
        surface red diffuse 1 0 0
        surface blue diffuse 0 0 1
        name pair list sphere 1 0 0 0 sphere blue 1 3 0 0 end
        object red pair translate 0 5 0
        applysurf blue
        sphere 1 9 9 9
        grid 2 2 2 sphere red 1 0 0 0 end
    """)
    colours = [obj.material.diffuse for obj in scene.objects]
    assert colours == [(1, 0, 0), (0, 0, 1), (0, 0, 1), (1, 0, 0)]
    assert scene.objects[0].mesh.vertices[:, 1].min() == pytest.approx(4.0, abs=1e-5)


def test_the_notes_triangle_list_and_options():
    scene = load_scene(os.path.join(SCENES, "p0_triangle.ray"))
    mesh = scene.objects[0].mesh
    np.testing.assert_allclose(mesh.vertices, [[0, 0, 0], [-1, 0, 1], [1, 0, 1]])
    np.testing.assert_allclose(mesh.normals[1], np.array([1, 1, 1]) / np.sqrt(3), atol=1e-6)
    assert scene.options.viewer == "infinite" and scene.options.mode == "phong"
    options = parse_scene("shading flat specular blinn specpower approx normalise max "
                          "sphere 1 0 0 0").options
    assert (options.mode, options.specular, options.power, options.normalise) == \
        ("flat", "blinn", "approx", "max")


def test_what_a_rasteriser_cannot_draw_is_reported_once_per_kind():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = parse_scene("maxdepth 4\nsample 3\nsurface glass transp 0.9 index 1.5 reflect 0.2\n"
                            "light 1 spot 0 0 5 0 0 0 10\nlight 1 extended 0.5 1 1 1\n"
                            "difference sphere glass 1 0 0 0 sphere 0.5 0 0 1 end\n"
                            "intersect sphere 1 0 0 0 sphere 1 0 0 1 end\n"
                            "sphere 1 0 0 0\n", "w.ray")
    messages = [str(w.message) for w in caught if issubclass(w.category, SceneFileWarning)]
    for word in ("transp", "shadows", "extended", "CSG", "reflect"):
        assert sum(word in message for message in messages) == 1, (word, messages)
    assert scene.options.maxdepth == 4 and scene.options.samples == 3   # kept
    assert not any("spot" in message for message in messages)   # spot lights are drawn
    assert all(message.startswith("w.ray:") for message in messages)
    assert len(scene.objects) == 5 and len(scene.lights) == 2


@pytest.mark.parametrize("text,line,column,words", [
    ("sphere 1 0 0 0\nbogus 1 2", 2, 1, ["unknown keyword", "bogus"]),
    ("sphere 1 0 0", 1, 12, ["the file ends after", "sphere centre"]),
    ("eyep 0 0 zz", 1, 10, ["expected"]),
    ("sphere nosuch 1 0 0 0", 1, 8, ["unknown surface", "nosuch"]),
    ("object nosuch", 1, 8, ["unknown object"]),
    ("list sphere 1 0 0 0", 1, 1, ["end"]),
    ("/* never closed", 1, 1, ["unterminated comment"]),
    ("screen 0 10", 1, 1, ["screen size"]),
    ("sphere 1 (1 / 0) 0 0", 1, 13, ["division by zero"]),
    ("sphere 1 1e999 0 0", 1, 10, ["finite"]),
    ("triangle 0 0 0 1 0 0", 1, 1, ["9 numbers"]),
    ("triangleuv 0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0", 1, 1, ["24 numbers", "got 16"]),
    ("triangleuv 0 0 0 0 0 1 0 0 1 0 0 0 0 1 1 0 0 1 0 0 0 1 0", 1, 1, ["24 numbers",
                                                                        "got 23"]),
    ("mesh missing.obj", 1, 6, ["no such mesh file"]),
    ('#include "missing.ray"', 1, 1, ["not found"]),
    ("triangles v 0 0 0 t 0 1 2 end", 1, 23, ["out of range"]),
    ("sphere -1 0 0 0", 1, 1, ["radius"]),
    ("surface s ambient 1e30 0 0", 1, 1, ["too large"]),
    ("light 1 point 1e20 0 0", 1, 1, ["too large"]),
])
def test_errors_name_file_line_and_column(text, line, column, words):
    with pytest.raises(ParseError) as caught:
        parse_scene(text, "bad.ray")
    message = str(caught.value)
    prefix = f"bad.ray:{line}:" if column is None else f"bad.ray:{line}:{column}:"
    assert message.startswith(prefix if column is not None else "bad.ray"), message
    for word in words:
        assert word in message, message
    assert "\n" not in message


def test_include_cycles_and_nesting_are_refused(tmp_path):
    (tmp_path / "a.ray").write_text('#include "b.ray"\n')
    (tmp_path / "b.ray").write_text('#include "a.ray"\n')
    with pytest.raises(ParseError, match="cycle"):
        load_scene(str(tmp_path / "a.ray"))
    deep = "list " * 100 + "sphere 1 0 0 0 " + "end " * 100
    with pytest.raises(ParseError, match="nested"):
        parse_scene(deep)
    with pytest.raises(ParseError, match="nested"):
        parse_scene("sphere " + "(" * 200 + "1" + ")" * 200 + " 0 0 0")


def test_include_and_mesh_paths_are_relative_to_the_scene(tmp_path):
    import trimesh

    trimesh.creation.box().export(str(tmp_path / "cube.stl"))
    (tmp_path / "surfaces.ray").write_text(NOTES_BLOCK)
    (tmp_path / "main.ray").write_text('#include "surfaces.ray"\nmesh abrass "cube.stl"\n')
    scene = load_scene(str(tmp_path / "main.ray"))
    assert scene.objects[0].material.name == "abrass" and len(scene.objects[0].mesh.faces) == 12


def _analytic_sphere(scene):
    """Pixels of the true sphere by ray casting, lit by the numpy reference."""
    camera = scene.camera
    origin, directions = camera.pixel_rays()
    offset = origin - np.zeros(3)
    b = directions @ offset
    c = offset @ offset - 1.0
    disc = b * b - c
    hit = disc > 0
    t = -b - np.sqrt(np.where(hit, disc, 0.0))
    points = origin + t[..., None] * directions
    normals = points / np.linalg.norm(points, axis=-1, keepdims=True)
    views = view_vectors(points, camera, "local")
    light = illuminate(points, normals, views, scene.objects[0].material, scene.lights,
                       scene.ambient)
    return hit, to_pixels(light)


def test_a_sphere_scene_agrees_with_the_analytic_sphere(renderer):
    text = NOTES_BLOCK + "eyep 0 -4 0 fov 40 screen 128 128 light 1 point 3 -5 4\n" \
                         "sphere abrass 1 0 0 0\n"
    errors = []
    for subdivisions in (3, 4, 5):
        scene = parse_scene(text, tessellation=Tessellation(sphere_subdivisions=subdivisions))
        image = renderer.render(scene)[..., :3].astype(int)
        hit, expected = _analytic_sphere(scene)
        inside = hit.copy()
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                inside &= np.roll(np.roll(hit, dy, 0), dx, 1)
        difference = np.abs(image - expected.astype(int)).max(axis=-1)
        errors.append(difference[inside].max())
        if subdivisions >= 4:
            assert difference[inside].max() <= 2
    assert errors[0] >= errors[-1]  # the error falls as the tessellation gets finer


def test_uv_spheres_and_averaged_normals():
    surface = parse_scene("tessellation uv 36 22 sphere 1 0 0 0")
    mesh = surface.objects[0].mesh
    # 36 x 22 polygons: quads (two triangles) and one triangle each at the poles
    assert len(mesh.faces) == 2 * 36 * 22 - 2 * 36
    np.testing.assert_allclose(mesh.normals, mesh.vertices / np.linalg.norm(
        mesh.vertices, axis=1, keepdims=True), atol=1e-6)
    averaged = parse_scene("tessellation uv 36 22 normals averaged sphere 1 0 0 0")
    assert averaged.objects[0].mesh.normals is None  # so they come from the faces
    from wgshade.geometry.mesh import vertex_normals
    angle = np.degrees(np.arccos(np.clip(np.sum(
        vertex_normals(averaged.objects[0].mesh) * mesh.normals, axis=1), -1, 1)))
    assert 0.0 < angle.max() < 10.0
    with pytest.raises(ParseError, match="slices"):
        parse_scene("tessellation uv 2 5 sphere 1 0 0 0")


# ----- Rayshade's semantics, where the review found wgshade differing

RED = "surface red diffuse 1 0 0\nsurface blue diffuse 0 0 1\n"


def test_applysurf_holds_from_where_it_stands_and_inside_its_list_only():
    scene = parse_scene(RED + "applysurf red\nsphere 1 0 0 0\napplysurf blue\nsphere 1 3 0 0\n"
                        "list applysurf red sphere 1 6 0 0 end\nsphere 1 9 0 0\n"
                        "list sphere 1 12 0 0 end\n")
    diffuse = [obj.material.diffuse for obj in scene.objects]
    assert diffuse == [(1, 0, 0), (0, 0, 1), (1, 0, 0), (0, 0, 1), (0, 0, 1)]


def test_an_object_with_no_surface_gets_rayshades_default_surface():
    material = parse_scene("sphere 1 0 0 0\n").objects[0].material
    assert (material.ambient, material.diffuse, material.specular, material.specpow) == \
        ((0.1, 0.1, 0.1), (0.6, 0.6, 0.6), (0.5, 0.5, 0.5), 12.0)


def test_surfaces_and_named_objects_inside_a_list():
    scene = parse_scene("list surface red diffuse 1 0 0 name ball sphere red 1 0 0 0 "
                        "object ball translate 2 0 0 end\n")
    assert len(scene.objects) == 1
    assert scene.objects[0].material.diffuse == (1, 0, 0)
    assert np.allclose(scene.objects[0].mesh.vertices.mean(axis=0), (2, 0, 0), atol=1e-6)


def test_planes_take_their_transforms_and_named_ones_wait_to_be_instanced():
    scene = parse_scene("plane 0 0 0 0 0 1 translate 0 0 -3 rotate 1 0 0 90\n")
    vertices = scene.objects[0].mesh.vertices
    assert np.allclose(vertices[:, 1], 3.0, atol=1e-3)  # z = -3 turned about x onto y = 3
    assert len(parse_scene("name floor plane 0 0 0 0 0 1\nsphere 1 0 0 3\n").objects) == 1
    instanced = parse_scene("name floor plane 0 0 0 0 0 1\nobject floor translate 0 0 -2\n")
    assert np.allclose(instanced.objects[0].mesh.vertices[:, 2], -2.0)


def test_a_define_in_an_included_file_holds_after_the_include(tmp_path):
    (tmp_path / "values.ray").write_text("#define RAD 2.5\n")
    (tmp_path / "scene.ray").write_text('#include "values.ray"\nsphere RAD 0 0 0\n')
    vertices = load_scene(str(tmp_path / "scene.ray")).objects[0].mesh.vertices
    assert np.isclose(np.linalg.norm(vertices, axis=1).max(), 2.5, rtol=1e-5)


def test_an_include_cycle_is_named_where_it_closes(tmp_path):
    (tmp_path / "a.ray").write_text('#include "b.ray"\n')
    (tmp_path / "b.ray").write_text('#include "a.ray"\n')
    with pytest.raises(ParseError, match=r"b\.ray:1:1: include cycle: a\.ray -> b\.ray -> a\.ray"):
        load_scene(str(tmp_path / "a.ray"))


def test_the_callers_tessellation_overrides_the_files():
    text = "tessellation 1 8\nsphere 1 0 0 0\ncylinder 1 0 0 0 0 0 1\n"
    by_file = parse_scene(text)
    assert len(by_file.objects[0].mesh.faces) == 20 * 4 ** 1
    assert len(by_file.objects[1].mesh.faces) == 2 * 8
    by_caller = parse_scene(text, tessellation=Tessellation(3, 12))
    assert len(by_caller.objects[0].mesh.faces) == 20 * 4 ** 3
    assert len(by_caller.objects[1].mesh.faces) == 2 * 12


def test_specpow_zero_adds_no_highlight_in_scene_files_as_in_rayshade():
    material = parse_scene("sphere specular 1 1 1 specpow 0 1 0 0 0\n").objects[0].material
    assert material.specular == (0.0, 0.0, 0.0)
    kept = parse_scene("sphere specular 1 1 1 specpow 0.5 1 0 0 0\n").objects[0].material
    assert kept.specular == (1.0, 1.0, 1.0)


@pytest.mark.parametrize("statement, column", [("fov 60 0", 8), ("fov 60 -30", 8),
                                               ("fov 0", 5), ("fov 180 30", 5)])
def test_field_of_view_angles_outside_0_to_180_are_refused(statement, column):
    with pytest.raises(ParseError, match=rf"<scene>:2:{column}: .*between 0 and 180"):
        parse_scene(f"sphere 1 0 0 0\n{statement}\n")


def test_a_vertical_angle_from_rayshades_rule_past_180_is_refused():
    with pytest.raises(InputError, match=r"<scene>:1:1: .*240 degrees"):
        parse_scene("fov 60 screen 100 400\nsphere 1 0 0 0\n")
    scene = parse_scene("fov 60\nsphere 1 0 0 0\n")
    with pytest.raises(InputError, match="240 degrees"):
        scene.camera.with_size(100, 400)


def test_transforms_after_a_texture_belong_to_the_texture():
    """Rayshade's grammar: Object Transforms Texture* with each Texture's own Transforms."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = parse_scene("surface red diffuse 1 0 0\n"
                            "sphere 1 0 0 0 translate 1 0 0 texture checker red translate 5 0 0 "
                            "scale 2 2 2 texture wood rotate 0 0 1 90\n"
                            "sphere 1 0 0 0 texture image tiles.img translate 0 9 0\n"
                            "sphere 1 0 0 0 texture image tiles.png smooth\n"
                            'sphere 1 0 0 0 texture image "tiles.img" map cylindrical\n'
                            "sphere 0.5 0 0 3", os.path.join(RAYSHADE, "t.ray"))
    centres = [obj.mesh.vertices.mean(axis=0) for obj in scene.objects]
    np.testing.assert_allclose(centres, [[1, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0],
                                         [0, 0, 3]], atol=1e-9)
    assert np.ptp(scene.objects[0].mesh.vertices[:, 0]) == pytest.approx(2.0)  # not scaled
    checker, wood = scene.objects[0].material.textures
    # each texture's space: the inverse of its own transforms, in the moved sphere's space
    np.testing.assert_allclose(checker.to_texture @ [12, 0, 0, 1], [1, 0, 0, 1])  # 12/2 - 5
    np.testing.assert_allclose(wood.to_texture @ [0, 1, 0, 1], [1, 0, 0, 1], atol=1e-12)
    assert checker.surface.diffuse == (1.0, 0.0, 0.0)
    moved, smooth, mapped = (obj.material.textures[0] for obj in scene.objects[1:4])
    np.testing.assert_allclose(moved.to_texture @ [0, 9, 0, 1], [0, 0, 0, 1])
    assert smooth.value("smooth") == 1.0 and mapped.mapping.kind == "cylindrical"
    assert moved.image is mapped.image   # (read once)
    assert not scene.objects[4].material.textures


def test_stripe_and_its_mappings_as_rayshades_grammar_has_them():
    """stripe Surface Width Bump [map uv | spherical | cylindrical | planar [C Up U]], then
    its transforms; bad input names its file and line."""
    scene = parse_scene("surface red diffuse 1 0 0\n"
                        "sphere 1 0 0 0 texture stripe red 0.1 0.5 scale 2 2 2\n"
                        "sphere 1 0 0 0 texture stripe diffuse 0 1 0 0.2 0 map planar\n"
                        "sphere 1 0 0 0 texture stripe red 0.1 0 map spherical 1 2 3 0 0 1 "
                        "1 0 0 translate 1 0 0\n"
                        "plane 0 0 0 0 0 1 texture stripe red 0.1 0 map cylindrical\n")
    first, planar, spherical, cylindrical = (obj.material.textures[0] for obj in scene.objects)
    assert first.kind == "stripe" and first.values == (0.1, 0.5)
    assert first.mapping.kind == "uv" and first.surface.diffuse == (1.0, 0.0, 0.0)
    np.testing.assert_allclose(first.own, np.diag([0.5, 0.5, 0.5, 1.0]))
    assert planar.mapping.kind == "planar" and planar.mapping.up == (0.0, 1.0, 0.0)
    assert planar.surface.diffuse == (0.0, 1.0, 0.0)
    assert spherical.mapping.centre == (1.0, 2.0, 3.0) and spherical.mapping.uaxis == (1, 0, 0)
    np.testing.assert_allclose(spherical.to_texture @ [1, 0, 0, 1], [0, 0, 0, 1])
    assert cylindrical.mapping.kind == "cylindrical"
    for text, message in (("texture stripe 0.1 0.5", "surface"),
                          ("texture stripe red 0.1", "stripe bump"),
                          ("texture stripe red 0.1 0 map conical", "unknown mapping"),
                          ("texture stripe red 0.1 0 map planar 0 0 0 1 0 0 1 0 0", "parallel"),
                          ("texture stripe red 0.1 0 map spherical 0 0 0 0 0 1", "u axis")):
        with pytest.raises(InputError, match=rf"<scene>:2:\d+: .*{message}"):
            parse_scene(f"surface red diffuse 1 0 0\nsphere 1 0 0 0 {text}")


def test_image_textures_options_as_rayshades_grammar_has_them(tmp_path):
    """image Filename, then in any order component NAME, tile U V, textsurf Surface, range HI
    LO, smooth, map ...; then its transforms. Bad input: a one-line error naming the file and
    line."""
    import imageio.v3 as iio

    grey = np.arange(12, dtype=np.uint8).reshape(3, 4) * 20
    iio.imwrite(tmp_path / "grey.png", grey)
    (tmp_path / "rgb.img").write_bytes(b"2 1\n" + bytes([1, 2, 3, 4, 5, 6]))
    file = str(tmp_path / "t.ray")
    scene = parse_scene("surface red diffuse 1 0 0\nsphere 1 0 0 0\n"
                        "  texture image grey.png component reflective range 2 0.5 tile 1 -2 "
                        "smooth map planar scale 2 2 2\n"
                        "sphere 1 0 0 0 texture image rgb.img textsurf red component diffuse "
                        "component specular\nsphere 1 0 0 0 texture image rgb.img", file)
    grey_texture, rgb_texture, plain = (obj.material.textures[0] for obj in scene.objects)
    assert grey_texture.component == "reflect" and grey_texture.mapping.kind == "planar"
    assert (grey_texture.value("hi"), grey_texture.value("lo")) == (2.0, 0.5)
    assert (grey_texture.value("tileu"), grey_texture.value("tilev")) == (1.0, -2.0)
    assert grey_texture.value("smooth") == 1.0
    np.testing.assert_allclose(grey_texture.to_texture @ [2, 0, 0, 1], [1, 0, 0, 1])
    # (the PNG's bottom row first; the raw file's rows as they come)
    np.testing.assert_array_equal(grey_texture.image.colours[0, :, 0], grey[-1])
    np.testing.assert_array_equal(rgb_texture.image.colours, [[[1, 2, 3], [4, 5, 6]]])
    assert rgb_texture.component == "specular" and rgb_texture.surface.diffuse == (1, 0, 0)
    assert plain.component == "colour" and plain.mapping.kind == "uv"
    assert (plain.value("hi"), plain.value("lo"), plain.value("smooth")) == (1.0, 0.0, 0.0)
    (tmp_path / "short.img").write_bytes(b"2 2\n" + bytes(6))
    (tmp_path / "junk.png").write_bytes(b"not a picture")
    for text, message in (("texture image nosuch.png", "cannot read image 'nosuch.png'"),
                          ("texture image short.img", "12 bytes"),
                          ("texture image junk.png", "cannot read image 'junk.png'"),
                          ("texture image rgb.img component shiny", "unknown image component"),
                          ("texture image rgb.img component bump", "must have 1 channel"),
                          ("texture image rgb.img tile 1", "the file ends"),
                          ("texture image rgb.img range 1 zz", "range low")):
        with pytest.raises(InputError, match=rf"t.ray:2:\d+: .*{message}") as raised:
            parse_scene(f"surface red diffuse 1 0 0\nsphere 1 0 0 0 {text}", file)
        assert "\n" not in str(raised.value)


def test_the_noise_textures_take_rayshades_arguments():
    """Rayshade's grammar: blotch Expr Surface, cloud 7 values (octaves an IExpr), sky 6,
    windy 8, mount Filename Expr Expr, gloss Expr; each with transforms of its own."""
    folder = os.path.join(os.path.dirname(__file__), "..", "rayshade")
    scene = parse_scene("surface red diffuse 1 0 0\n"
                        "sphere 1 0 0 0 translate 1 0 0 texture blotch 0.2 red scale 2 2 2\n"
                        "sphere 1 0 0 0 texture cloud 0.5 0.5 2 6 0.4 0.6 0.3 scale 0.5 0.5 0.5\n"
                        "sphere 1 0 0 0 texture sky 0.8 0.5 2 5 0.6 0.45\n"
                        "sphere 1 0 0 0 texture windy 0.6 0.5 1 0.5 4 2 0.5 0.3\n"
                        "sphere 1 0 0 0 texture mount mount.map 0.3 0.4\n"
                        "sphere 1 0 0 0 texture gloss 0.9\n",
                        os.path.join(folder, "noise.ray"))
    textures = [obj.material.textures[0] for obj in scene.objects]
    assert [t.kind for t in textures] == ["blotch", "cloud", "sky", "windy", "mount", "gloss"]
    blotch, cloud, sky, windy, mount, gloss = textures
    assert blotch.values == (0.2,) and blotch.surface.diffuse == (1.0, 0.0, 0.0)
    # the point: in the moved sphere's space, by the texture's scale's inverse; the ray
    # (cloud's): back through the sphere's translate, then by the scale itself (TextRayToPrim)
    np.testing.assert_allclose(blotch.to_texture @ [5, 0, 0, 1], [2.5, 0, 0, 1])
    np.testing.assert_allclose(blotch.to_ray @ [5, 0, 0, 1], [8, 0, 0, 1])
    np.testing.assert_allclose(cloud.to_ray @ [2, 0, 0, 1], [1, 0, 0, 1])
    assert cloud.value("transcale") == 0.3 and cloud.value("octaves") == 6
    assert sky.value("lthresh") == 0.45 and windy.value("offset") == 0.3
    assert mount.value("slope") == 0.4 and mount.colormap.shape == (256, 3)
    assert gloss.value("glossiness") == 0.9


@pytest.mark.parametrize("text,words", [
    ("texture blotch 0.2 nosuch", "nosuch"),
    ("texture cloud 0.5 0.5 2 6.5 0.4 0.6 0.3", "octaves must be a whole number"),
    ("texture sky 0.8 0.5 2 5 0.6", "sky lthresh"),
    ("texture windy 0.6 0.5 1 0.5 4 2 0.5 x", "windy offset"),
    ("texture mount nowhere.map 0.3 0.4", "cannot read colour map"),
    ("texture gloss", "gloss glossiness"),
    ("texture fbm 0 1 0.5 0 6 0", "lambda 0 gives the octaves no finite weight"),
    ("texture sky 0.5 0.25 -2 4 0.3 0.6", "lambda -2 gives the octaves no finite weight"),
    ("texture checker", "the file ends after 'checker', where a surface was expected"),
    ("texture checker red scale 1e-300 1e-300 1e-300", "degenerate scale 1e-300"),
    ("scale 1e-6 1 1", "degenerate scale 1e-06 1 1"),
])
def test_a_bad_noise_texture_argument_names_its_line(text, words):
    with pytest.raises(ParseError) as caught:
        parse_scene(f"surface red diffuse 1 0 0\nsphere 1 0 0 0 {text}\n",
                    "bad.ray")
    message = str(caught.value)
    assert message.startswith("bad.ray:2:") and words in message and "\n" not in message


def test_rayshades_other_spellings_and_three_value_cutoff():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = parse_scene("cutoff 0.1 0.2 0.3\nsurface glass diffuse 0.2 0.2 0.2 "
                            "transparent 0.9 index 1.5 reflective 0.3 translucency 0.5 1 1 1 10 "
                            "noshadow\nsphere glass 1 0 0 0\nsphere glass reflective 0.7 1 3 0 0")
    assert scene.objects[0].material.reflect == 0.3 and not scene.objects[0].material.shadowed
    assert scene.objects[1].material.reflect == 0.7
    glass = scene.objects[0].material
    assert (glass.translucency, glass.translucent, glass.stexp) == (0.5, (1.0, 1.0, 1.0), 10.0)


def test_the_ray_tree_statements_and_the_trace_mode_warnings():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        scene = parse_scene("maxdepth 2\ncutoff 0.01 0.02 0.03\nshading trace\n"
                            "surface m diffuse 1 1 1 reflect 0.5\nsphere m 1 0 0 0\n"
                            "sphere 1 3 0 0", "t.ray")
    assert scene.options.mode == "trace" and scene.options.maxdepth == 2
    assert scene.options.cutoff == (0.01, 0.02, 0.03)
    assert not caught   # reflections and shadows are drawn: nothing to warn of
    assert parse_scene("cutoff 0.05\nsphere 1 0 0 0").options.cutoff == (0.05,) * 3
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parse_scene("shading trace\nsurface m reflect 0.5\nsphere m 1 0 0 0\nsphere 1 3 0 0",
                    "t.ray", mode="phong")
    messages = [str(w.message) for w in caught]
    assert any("t.ray:2:11: 'reflect' is drawn in the trace mode only" in m for m in messages)
    assert any("shadows are drawn in the trace mode only" in m for m in messages)


def test_a_file_that_ends_too_soon_names_the_line_where_it_ends():
    """The error named no line ('count.ray: end of file: ...'); now the last token's."""
    from wgshade.formats.rayshade.tokens import ParseError

    text = "eyep 0 -5 0\nlight 1 point 0 -5 5\n\nsphere 1 0 0"
    with pytest.raises(ParseError, match=r"^count\.ray:4:12: the file ends after '0', where "
                                         r"sphere centre was expected"):
        parse_scene(text, "count.ray")
    with pytest.raises(ParseError, match=r"^count\.ray:1:1: the file ends after .light., where "
                                         r"light intensity was expected"):
        parse_scene("light", "count.ray")


@pytest.mark.parametrize("text, line", [("eyep 0 0 0\nlookp 0 0 0\nsphere 1 0 0 0\n", 2),
                                        ("eyep 0 -10 0\nsphere 1 0 0 0\nup 0 1 0\n", 3)])
def test_a_camera_that_cannot_be_names_its_statement(text, line):
    """The eye on its look point, or an up along the view, names the last eyep, lookp or up
    statement (it named no line, or the fov's)."""
    with pytest.raises(InputError, match=rf"^cam.ray:{line}:1: camera "):
        parse_scene(text, "cam.ray")


def test_a_scene_with_no_objects_is_said():
    with pytest.warns(SceneFileWarning, match="no objects"):
        parse_scene("eyep 0 -10 0\n", "empty.ray")


def write_height_field(path, heights: np.ndarray, size: int | None = None) -> None:
    """Rayshade's height field file: its size as an int, then its rows of floats."""
    with open(path, "wb") as stream:
        np.array([len(heights) if size is None else size], np.int32).tofile(stream)
        np.asarray(heights, np.float32).tofile(stream)


def test_a_height_field_is_rayshades_cells_of_two_flat_triangles(tmp_path):
    """hf.c: heights[y][x] at (x, y) / (N - 1); each cell (x, y) (x+1, y) (x, y+1) and
    (x+1, y) (x+1, y+1) (x, y+1); a cell's triangle with an unset corner (<= -1000) is left
    out; each triangle flat; the field moved by the transforms after it."""
    heights = np.array([[0.0, 1.0, 2.0], [0.5, -1000.0, 0.0], [1.0, 1.0, 1.0]])
    write_height_field(tmp_path / "field.hf", heights)
    (tmp_path / "s.ray").write_text("heightfield field.hf translate 0 0 5\n")
    mesh = load_scene(str(tmp_path / "s.ray")).objects[0].mesh
    corners = mesh.vertices[mesh.faces]
    # 8 triangles in 4 cells, less the 6 that touch (1, 1): the first cell's lower one, and
    # the last cell's upper one
    assert len(corners) == 2
    np.testing.assert_allclose(corners[0], [[0, 0, 5], [0.5, 0, 6], [0, 0.5, 5.5]])
    np.testing.assert_allclose(corners[1], [[1, 0.5, 5], [1, 1, 6], [0.5, 1, 6]])
    normal = np.cross(corners[0, 1] - corners[0, 0], corners[0, 2] - corners[0, 0])
    np.testing.assert_allclose(mesh.normals[mesh.faces[0]],
                               np.tile(normal / np.linalg.norm(normal), (3, 1)))


@pytest.mark.parametrize("heights,size,words", [
    (None, None, "cannot read height field 'field.hf'"),
    (np.zeros((3, 3)), 1, "size must be 2 to"),
    (np.zeros((2, 3)), 3, "3 x 3 heights need 40 bytes, the file has 28"),
    (np.full((2, 2), -1000.0), None, "no cell whose corners are all set"),
])
def test_a_bad_height_field_names_its_line(tmp_path, heights, size, words):
    if heights is not None:
        write_height_field(tmp_path / "field.hf", heights, size)
    (tmp_path / "s.ray").write_text("sphere 1 0 0 0\nheightfield field.hf\n")
    with pytest.raises(ParseError) as caught:
        load_scene(str(tmp_path / "s.ray"))
    message = str(caught.value)
    assert ":2:" in message and words in message and "\n" not in message


def test_a_sky_or_cloud_is_said_to_let_light_through_in_the_trace_mode_only():
    text = ("surface white diffuse 0.8 0.8 0.8\n"
            "sphere white 2 0 0 0 texture cloud 0.4 0.4 2.1 5 0.4 0.55 0.4\n")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        parse_scene(text, "c.ray", mode="phong")
        raster = [str(w.message) for w in caught]
        caught.clear()
        parse_scene(text, "c.ray", mode="trace")
        traced = [str(w.message) for w in caught]
    assert any(m.startswith("c.ray:2:") and "'cloud' lets light through in the trace mode only"
               in m for m in raster), raster
    assert not any("lets light through" in m for m in traced)
