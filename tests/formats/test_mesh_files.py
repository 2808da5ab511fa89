"""Meshes as users have them: unmerged STL corners, sharp edges, far-away coordinates, framing."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
import trimesh

import wgshade
from scenes import PLASTIC, assert_matches, expected_pixels, hits_for
from wgshade.geometry.framing import VIEWS, frame, framing_camera
from wgshade.geometry.mesh import averaged_vertex_normals, creased_normals, face_normals
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError, SceneWarning
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.options import RenderOptions

MATTE = Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.6, 0.5), specular=(0.0, 0.0, 0.0),
                 specpow=1.0)


def _welded_sphere(subdivisions: int = 2) -> trimesh.Trimesh:
    return trimesh.creation.icosphere(subdivisions=subdivisions)


def _sphere_scene(mesh: Mesh, **options: object) -> Scene:
    return Scene([Object(mesh, PLASTIC)], [Light.point((2.0, -3.0, 3.0), (0.9, 0.8, 0.7))],
                 Camera(eye=(0.0, -4.0, 1.0), look=(0.0, 0.0, 0.0), fov=38.0, width=96,
                        height=96), options=RenderOptions(**options))  # type: ignore[arg-type]


def test_an_stl_file_keeps_its_corners_and_shades_smooth(renderer, tmp_path):
    sphere = _welded_sphere()
    path = tmp_path / "sphere.stl"
    sphere.export(str(path))
    unmerged = wgshade.load_mesh(str(path), crease=None)
    assert len(unmerged.vertices) == 3 * len(unmerged.faces)   # every corner of its own
    welded = Mesh(np.asarray(sphere.vertices), np.asarray(sphere.faces))
    for mode in ("gouraud", "phong"):
        scene = _sphere_scene(welded, mode=mode)
        hits = hits_for(scene)
        image = renderer.render(_sphere_scene(unmerged, mode=mode))
        assert_matches(image, expected_pixels(scene, hits, mode), hits.face >= 0)
        flat = renderer.render(_sphere_scene(unmerged, mode="flat"))
        assert np.abs(image.astype(int) - flat.astype(int)).max() > 10  # not faceted
    # the default crease of a mesh file keeps a sphere smooth too
    creased = wgshade.load_mesh(str(path))
    image = renderer.render(_sphere_scene(creased, mode="gouraud"))
    scene = _sphere_scene(welded, mode="gouraud")
    hits = hits_for(scene)
    assert_matches(image, expected_pixels(scene, hits, "gouraud"), hits.face >= 0)


def test_unmerged_corners_share_the_averaged_normal_of_their_point():
    sphere = _welded_sphere(1)
    faces = np.asarray(sphere.faces)
    corners = np.asarray(sphere.vertices)[faces.reshape(-1)]
    split = averaged_vertex_normals(corners, np.arange(len(corners)).reshape(-1, 3))
    # the notes' Nv: the normalised sum of the unit normals of the faces round the point
    unit = face_normals(np.asarray(sphere.vertices), faces)
    summed = np.zeros((len(sphere.vertices), 3))
    np.add.at(summed, faces.reshape(-1), np.repeat(unit, 3, axis=0))
    expected = summed / np.linalg.norm(summed, axis=1, keepdims=True)
    np.testing.assert_allclose(split, expected[faces.reshape(-1)], atol=1e-6)


def _cube() -> tuple[np.ndarray, np.ndarray]:
    box = trimesh.creation.box()
    return np.asarray(box.vertices), np.asarray(box.faces)


def test_a_crease_splits_the_cube_at_its_edges():
    vertices, faces = _cube()
    assert len(vertices) == 8
    mesh = Mesh(vertices, faces, crease=60.0)
    assert len(mesh.vertices) == 24 and mesh.normals is not None
    corner_normals = mesh.normals[mesh.faces]                       # (F, 3, 3)
    np.testing.assert_allclose(corner_normals,
                               np.repeat(face_normals(mesh.vertices, mesh.faces)[:, None], 3,
                                         axis=1), atol=1e-6)
    smooth = Mesh(vertices, faces)
    assert smooth.normals is None and len(smooth.vertices) == 8


def test_a_hinge_shares_its_normal_below_the_crease_angle_and_splits_above_it():
    for opening in (30.0, 80.0):
        tilt = math.radians(opening)
        vertices = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.5, 0.0],
                             [-math.cos(tilt), 0.5, math.sin(tilt)]])
        faces = np.array([[0, 2, 1], [0, 1, 3]])
        normals = face_normals(vertices, faces)
        between = math.degrees(math.acos(float(np.clip(normals[0] @ normals[1], -1, 1))))
        assert abs(between - opening) < 1e-6
        for crease, shared in ((opening + 5.0, True), (opening - 5.0, False)):
            new_vertices, _, _, source = creased_normals(vertices, faces, crease)
            assert (len(new_vertices) == 4) == shared
            assert sorted(set(source.tolist())) == [0, 1, 2, 3]


def test_a_cube_with_a_crease_renders_as_flat_shading_does(renderer):
    vertices, faces = _cube()
    camera = Camera(eye=(2.2, -3.0, 2.6), look=(0.0, 0.0, 0.0), fov=40.0, width=96, height=96)
    lights = [Light.directional((0.4, -1.0, 0.8))]

    def shaded(mesh: Mesh, mode: str) -> np.ndarray:
        return renderer.render(Scene([Object(mesh, MATTE)], lights, camera), mode=mode)

    flat = shaded(Mesh(vertices, faces), "flat")
    for mode in ("gouraud", "phong"):
        creased = shaded(Mesh(vertices, faces, crease=45.0), mode)
        melted = shaded(Mesh(vertices, faces), mode)
        covered = flat[..., :3].max(axis=-1) > 0
        assert covered.sum() > 1000
        assert np.abs(creased.astype(int) - flat.astype(int))[covered].max() <= 1
        assert np.abs(melted.astype(int) - flat.astype(int))[covered].max() > 20


def test_a_cylinder_file_keeps_round_sides_and_flat_caps(tmp_path):
    path = tmp_path / "cylinder.ply"
    trimesh.creation.cylinder(radius=0.5, height=2.0, sections=24).export(str(path))
    mesh = wgshade.load_mesh(str(path))
    assert mesh.normals is not None
    corner_normals = mesh.normals[mesh.faces]
    face_up = np.abs(face_normals(mesh.vertices, mesh.faces)[:, 2]) > 0.99
    # caps: every corner's normal is the cap's; sides: horizontal, pointing out from the axis
    np.testing.assert_allclose(np.abs(corner_normals[face_up][..., 2]), 1.0, atol=1e-6)
    side = corner_normals[~face_up]
    np.testing.assert_allclose(side[..., 2], 0.0, atol=1e-6)
    radial = mesh.vertices[mesh.faces][~face_up][..., :2]
    radial /= np.linalg.norm(radial, axis=-1, keepdims=True)
    # the plain average of the facets round a corner: radial to within half a facet's angle
    half_facet = math.radians(360.0 / 24 / 2)
    assert np.all(np.einsum("...k,...k->...", side[..., :2], radial) > math.cos(half_facet))
    with pytest.raises(InputError, match="crease"):
        Mesh(mesh.vertices, mesh.faces, crease=200.0)


def _write_double_ply(path: str, vertices: np.ndarray, faces: np.ndarray) -> None:
    lines = ["ply", "format ascii 1.0", f"element vertex {len(vertices)}",
             "property double x", "property double y", "property double z",
             f"element face {len(faces)}", "property list uchar int vertex_indices",
             "end_header"]
    lines += [" ".join(repr(float(c)) for c in vertex) for vertex in vertices]
    lines += ["3 " + " ".join(str(int(i)) for i in face) for face in faces]
    with open(path, "w") as stream:
        stream.write("\n".join(lines) + "\n")


@pytest.mark.parametrize("offset", [(1e5, 0.0, 0.0), (1e7, -3e6, 2e7), (5e5, 4e6, 0.0)])
def test_a_small_bumpy_mesh_far_from_the_origin_renders_as_at_the_origin(renderer, tmp_path,
                                                                         offset):
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.08)
    bumps = 1.0 + 0.08 * np.sin(np.asarray(sphere.vertices) @ np.array([90.0, 70.0, 50.0]))
    vertices = np.asarray(sphere.vertices) * bumps[:, None]
    faces = np.asarray(sphere.faces)
    shift = np.array(offset)
    path = str(tmp_path / "far.ply")
    _write_double_ply(path, vertices + shift, faces)
    with warnings.catch_warnings():
        warnings.simplefilter("error")        # not one face is taken for degenerate
        far = wgshade.load_mesh(path, crease=None)
    assert len(far.faces) == len(faces)
    near = Mesh(vertices, faces)

    def scene(mesh: Mesh, at: np.ndarray) -> Scene:
        return Scene([Object(mesh, PLASTIC)],
                     [Light.point(tuple(at + (0.3, -0.4, 0.35)), attenuation="soft"),
                      Light.directional((-1.0, -0.3, 0.5), (0.2, 0.2, 0.3))],
                     Camera(eye=tuple(at + (0.05, -0.3, 0.1)), look=tuple(at), fov=40.0,
                            width=96, height=96))

    for mode in ("phong", "gouraud", "flat", "wireframe"):
        here = renderer.render(scene(near, np.zeros(3)), mode=mode).astype(int)
        there = renderer.render(scene(far, shift), mode=mode).astype(int)
        covered = here[..., :3].max(axis=-1) > 0
        assert covered.sum() > 1000
        # pixels, not blocks: a coverage that differs at most along a few edge pixels
        differing = np.abs(here - there).max(axis=-1) > 1
        assert differing.sum() <= 0.005 * covered.sum(), (mode, int(differing.sum()))


def test_framing_fills_a_wide_picture_and_views_turn_round_the_up_axis():
    low, high = np.array([-2.0, -0.5, -1.0]), np.array([2.0, 0.5, 1.0])   # a wide teapot box
    corners = np.array([[(low, high)[(k >> a) & 1][a] for a in range(3)] for k in range(8)])
    for view in VIEWS:
        camera = framing_camera(corners, 800, 300, view=view)
        pixels = camera.project(corners)
        assert np.all(pixels >= -1e-6) and np.all(pixels <= np.array([800, 300]) + 1e-6)
        extent = (pixels.max(axis=0) - pixels.min(axis=0)) / np.array([800, 300])
        assert extent.max() > 0.9, (view, extent)
    front = framing_camera(corners, 400, 400, view="front", up="z")
    assert np.allclose(front.basis()[1], (0.0, 0.0, 1.0))           # z up in the picture
    assert front.eye[1] < low[1] and np.allclose(front.eye[::2], 0.0)  # from -y, Blender's front
    top = framing_camera(corners, 400, 400, view="top", up="z")
    assert top.eye[2] > high[2] and np.allclose(top.basis()[1], (0.0, 1.0, 0.0))
    back = framing_camera(corners, 400, 400, view="back", up="y")
    assert back.eye[2] < low[2]


def test_frame_makes_a_lit_framed_scene_and_a_bare_scene_warns(renderer):
    mesh = wgshade.Mesh(np.asarray(_welded_sphere(3).vertices) * 0.1 + 5.0,
                        np.asarray(_welded_sphere(3).faces))
    bare = Scene(objects=[Object(mesh)])
    with pytest.warns(SceneWarning, match="no light"):
        renderer.render(bare)
    framed = wgshade.frame(mesh, 200, 100)
    assert framed.lights and (framed.camera.width, framed.camera.height) == (200, 100)
    image = renderer.render(framed)
    covered = image[..., :3].max(axis=-1) > 0
    rows, columns = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    assert rows.max() - rows.min() > 85                        # fills the height
    assert abs((rows.max() + rows.min()) / 2 - 50) < 3                # centred
    assert abs((columns.max() + columns.min()) / 2 - 100) < 3
    assert frame(bare).camera.eye != bare.camera.eye and frame(bare).lights


def test_objects_refuse_what_is_not_a_mesh_where_they_are_made():
    with pytest.raises(InputError, match="mesh_from_trimesh"):
        Object(trimesh.creation.box())  # type: ignore[arg-type]
    with pytest.raises(InputError, match="Material"):
        Object(Mesh(*_cube()), material=(1, 0, 0))  # type: ignore[arg-type]


def test_a_colour_above_one_warns():
    with pytest.warns(SceneWarning, match="above 1"):
        Material(diffuse=(200, 100, 50))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Material(diffuse=(1.0, 0.5, 0.0))


def test_a_merged_file_with_colours_or_materials_says_they_are_not_read(tmp_path):
    from wgshade.geometry.mesh import GeometryWarning

    coloured = trimesh.creation.box()
    coloured.visual.vertex_colors = [255, 0, 0, 255]
    coloured.export(str(tmp_path / "red.ply"))
    shiny = trimesh.creation.icosphere(1)
    shiny.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(baseColorFactor=[0, 0, 255, 255]))
    trimesh.Scene([coloured, shiny]).export(str(tmp_path / "parts.glb"))
    trimesh.creation.box().export(str(tmp_path / "plain.ply"))
    for name, words in (("red.ply", "materials are not read here: it is"),
                        ("parts.glb", "are not read here: its 2 parts are drawn as one mesh")):
        with pytest.warns(GeometryWarning, match=words):
            wgshade.load_mesh(str(tmp_path / name))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        wgshade.load_mesh(str(tmp_path / "plain.ply"))


def test_a_closed_mesh_wound_inside_out_warns_and_is_drawn_lit(renderer):
    from wgshade.geometry.mesh import closed_winding, is_closed

    sphere = _welded_sphere(2)
    vertices, faces = np.asarray(sphere.vertices), np.asarray(sphere.faces)
    inside_out = Mesh(vertices, faces[:, ::-1], name="inside-out")
    assert closed_winding(inside_out.faces, inside_out.vertices) == -1
    outward = renderer.render(_sphere_scene(Mesh(vertices, faces), mode="gouraud"))
    with pytest.warns(SceneWarning, match="inside out"):
        turned = renderer.render(_sphere_scene(inside_out, mode="gouraud"))
    assert np.abs(turned.astype(int) - outward.astype(int)).max() <= 1
    far = vertices * 0.01 + 1e7
    assert is_closed(faces, far) and closed_winding(faces[:, ::-1], far) == -1


def _pbr_box(colour: tuple[int, int, int], x: float, metallic: float = 0.0,
             roughness: float = 0.5) -> trimesh.Trimesh:
    box = trimesh.creation.box(extents=(0.8, 0.8, 0.8))
    box.apply_translation((x, 0.0, 0.0))
    box.visual = trimesh.visual.TextureVisuals(material=trimesh.visual.material.PBRMaterial(
        baseColorFactor=[*colour, 255], metallicFactor=metallic, roughnessFactor=roughness))
    return box


def test_a_glb_of_parts_becomes_objects_in_their_own_materials(renderer, tmp_path):
    path = tmp_path / "parts.glb"
    colours = [(255, 0, 0), (0, 255, 0), (0, 0, 255)]
    trimesh.Scene([_pbr_box(colour, 1.2 * (k - 1)) for k, colour in enumerate(colours)]
                  ).export(str(path))
    objects = wgshade.load_objects(str(path))
    assert len(objects) == 3
    by_colour = {tuple(np.round(obj.material.diffuse, 6)): obj for obj in objects}
    for colour in colours:
        base = np.array(colour) / 255.0
        material = by_colour[tuple(base)].material
        # glTF metallic 0, roughness 0.5: diffuse B, specular 0.04, n = 2 / (0.5^2)^2 - 2 = 30
        np.testing.assert_allclose(material.specular, 0.04)
        assert material.specpow == pytest.approx(30.0)
        np.testing.assert_allclose(material.ambient, base / 6.0)
    scene = frame(objects, 240, 96, view="front", up="y")
    image = renderer.render(scene)[..., :3].astype(int)
    for obj, colour in zip(objects, [tuple(np.round(np.array(o.material.diffuse) * 255))
                                     for o in objects]):
        centre = scene.camera.project(obj.mesh.vertices.mean(axis=0, keepdims=True))[0]
        pixel = image[int(centre[1]), int(centre[0])]
        assert int(np.argmax(pixel)) == int(np.argmax(colour))           # its own colour
        assert pixel.max() > 60 and sorted(pixel)[1] < pixel.max() / 3


def test_metal_and_roughness_map_onto_the_notes_model():
    from wgshade.formats.mesh_materials import pbr_material

    gold = pbr_material((1.0, 0.78, 0.34), metallic=1.0, roughness=0.3)
    np.testing.assert_allclose(gold.diffuse, 0.0)
    np.testing.assert_allclose(gold.specular, (1.0, 0.78, 0.34))
    assert gold.specpow == pytest.approx(2.0 / 0.09 ** 2 - 2.0)
    half = pbr_material((1.0, 0.5, 0.0), metallic=0.5, roughness=0.05)
    np.testing.assert_allclose(half.diffuse, (0.5, 0.25, 0.0))
    np.testing.assert_allclose(half.specular, (0.52, 0.27, 0.02))
    assert half.specpow == 1000.0                       # a mirror's exponent, held at 1000
    unspecified = pbr_material((0.5, 0.5, 0.5), metallic=None, roughness=None)  # glTF: 1 and 1
    np.testing.assert_allclose(unspecified.diffuse, 0.0)
    assert unspecified.specpow == 1.0


def test_an_obj_with_mtl_materials_is_read_per_material(tmp_path):
    (tmp_path / "two.mtl").write_text("newmtl red\nKa 1 1 1\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\n"
                                      "Ns 40\nnewmtl blue\nKd 0.1 0.1 0.8\n")
    first, second = trimesh.creation.box(), trimesh.creation.box()
    second.apply_translation((2.0, 0.0, 0.0))
    lines = ["mtllib two.mtl", "o first", "usemtl red"]
    lines += [f"v {x} {y} {z}" for x, y, z in first.vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in first.faces]
    lines += ["o second", "usemtl blue"] + [f"v {x} {y} {z}" for x, y, z in second.vertices]
    lines += [f"f {a + 9} {b + 9} {c + 9}" for a, b, c in second.faces]
    (tmp_path / "two.obj").write_text("\n".join(lines) + "\n")
    materials = {obj.material.name: obj.material
                 for obj in wgshade.load_objects(str(tmp_path / "two.obj"))}
    red, blue = materials["red"], materials["blue"]
    assert red.diffuse == (0.8, 0.1, 0.1) and red.specular == (0.5, 0.5, 0.5)
    assert red.specpow == 40.0
    np.testing.assert_allclose(red.ambient, np.array(red.diffuse) / 6.0)  # not Ka 1 1 1
    assert blue.diffuse == (0.1, 0.1, 0.8) and blue.specular == (0.0, 0.0, 0.0)


def test_one_vertex_colour_is_a_material_and_a_texture_needs_coordinates(tmp_path):
    from PIL import Image

    from wgshade.geometry.mesh import GeometryWarning

    uniform = trimesh.creation.box()
    uniform.visual.vertex_colors = [51, 102, 204, 255]
    uniform.export(str(tmp_path / "uniform.ply"))
    (only,) = wgshade.load_objects(str(tmp_path / "uniform.ply"))
    np.testing.assert_allclose(only.material.diffuse, (0.2, 0.4, 0.8))
    varying = trimesh.creation.box()
    varying.visual.vertex_colors = np.tile([[255, 0, 0, 255], [0, 0, 255, 255]], (4, 1))
    varying.export(str(tmp_path / "varying.ply"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")                      # drawn, so nothing to say
        (painted,) = wgshade.load_objects(str(tmp_path / "varying.ply"))
    assert painted.mesh.colours is not None
    textured = trimesh.creation.box()
    textured.visual = trimesh.visual.TextureVisuals(
        uv=np.random.default_rng(1).random((8, 2)),
        image=Image.fromarray(np.full((4, 4, 3), 200, np.uint8)))
    textured.export(str(tmp_path / "textured.obj"))
    (drawn,) = wgshade.load_objects(str(tmp_path / "textured.obj"))
    assert drawn.material.texture is not None and drawn.mesh.uvs is not None
    untextured = trimesh.creation.box()
    untextured.visual = trimesh.visual.TextureVisuals(
        material=trimesh.visual.material.PBRMaterial(
            baseColorTexture=Image.fromarray(np.full((4, 4, 3), 200, np.uint8))))
    trimesh.Scene([untextured]).export(str(tmp_path / "no_uvs.glb"))
    with pytest.warns(GeometryWarning, match="1 textured part.s. have no texture coordinates"):
        wgshade.load_objects(str(tmp_path / "no_uvs.glb"))


def _painted_sphere() -> Mesh:
    sphere = trimesh.creation.icosphere(subdivisions=2)
    vertices = np.asarray(sphere.vertices)
    colours = np.clip(0.5 + 0.5 * vertices[:, [0, 2, 1]] * (1.0, -1.0, 1.0), 0.0, 1.0)
    return Mesh(vertices, np.asarray(sphere.faces), colours=colours)


@pytest.mark.parametrize("mode,interpolation", [
    ("flat", "perspective"), ("gouraud", "perspective"), ("phong", "perspective"),
    ("gouraud", "screen"), ("phong", "screen"), ("gouraud", "scanline"), ("phong", "scanline")])
def test_vertex_colours_scale_ambient_and_diffuse_in_every_mode(renderer, mode, interpolation):
    mesh = _painted_sphere()
    # over triangles the scan-line algorithm interpolates as screen space does
    scene = _sphere_scene(mesh, mode=mode, interpolation=interpolation.replace("scanline",
                                                                               "screen"))
    hits = hits_for(scene)
    image = renderer.render(scene, interpolation=interpolation)
    assert_matches(image, expected_pixels(scene, hits, mode), hits.face >= 0)
    plain = renderer.render(_sphere_scene(Mesh(mesh.vertices, mesh.faces), mode=mode,
                                          interpolation=interpolation))
    assert np.abs(image.astype(int) - plain.astype(int)).max() > 40   # the colours show


def test_face_colours_are_flat_shadings_own_and_follow_transforms(renderer):
    from wgshade.geometry.primitives import transformed

    mesh = _painted_sphere()
    face_colours = 1.0 - mesh.colours[mesh.faces].mean(axis=1)   # far from the corners' mean
    painted = Mesh(mesh.vertices, mesh.faces, colours=mesh.colours, face_colours=face_colours)
    scene = _sphere_scene(painted, mode="flat")
    hits = hits_for(scene)
    image = renderer.render(scene)
    assert_matches(image, expected_pixels(scene, hits, "flat"), hits.interior())
    by_corners = renderer.render(_sphere_scene(mesh, mode="flat"))
    assert np.abs(image.astype(int) - by_corners.astype(int)).max() > 20
    # the other modes draw the vertex colours
    gouraud = renderer.render(_sphere_scene(painted, mode="gouraud"))
    assert np.array_equal(gouraud, renderer.render(_sphere_scene(mesh, mode="gouraud")))
    np.testing.assert_allclose(transformed(painted, np.diag([2.0, 2.0, 2.0, 1.0])).face_colours,
                               face_colours)
    with pytest.raises(InputError, match="face colours"):
        Mesh(mesh.vertices, mesh.faces, face_colours=np.ones((3, 3)))


def test_vertex_colours_follow_a_crease_split_and_transforms():
    from wgshade.geometry.primitives import transformed

    vertices, faces = _cube()
    colours = (vertices + 0.5)                     # each corner of the unit cube its own colour
    mesh = Mesh(vertices, faces, crease=45.0, colours=colours)
    assert len(mesh.vertices) == 24
    np.testing.assert_allclose(mesh.colours, mesh.vertices + 0.5)
    moved = transformed(mesh, np.diag([2.0, 2.0, 2.0, 1.0]))
    np.testing.assert_allclose(moved.colours, mesh.colours)
    with pytest.raises(InputError, match="colours"):
        Mesh(vertices, faces, colours=np.full((8, 3), 2.0))
    with pytest.raises(InputError, match="colours"):
        Mesh(vertices, faces, colours=np.ones((7, 3)))
    np.testing.assert_allclose(Mesh(vertices, faces, colours=np.full((8, 4), 255, np.uint8)
                                    ).colours, 1.0)


def test_a_file_s_vertex_and_face_colours_are_drawn(renderer, tmp_path):
    painted = _painted_sphere()
    sphere = trimesh.Trimesh(painted.vertices, painted.faces, process=False)
    sphere.visual.vertex_colors = np.round(painted.colours * 255).astype(np.uint8)
    sphere.export(str(tmp_path / "painted.ply"))
    (obj,) = wgshade.load_objects(str(tmp_path / "painted.ply"))
    np.testing.assert_allclose(obj.mesh.colours, np.round(painted.colours * 255) / 255)
    np.testing.assert_allclose(obj.material.diffuse, 1.0)       # a white surface under them
    beside = trimesh.creation.box()
    beside.apply_translation((3.0, 0.0, 0.0))
    trimesh.Scene([sphere, beside]).export(str(tmp_path / "painted.glb"))
    parts = wgshade.load_objects(str(tmp_path / "painted.glb"))
    assert len(parts) == 2
    (glb_sphere,) = [part for part in parts if part.mesh.colours is not None]
    assert len(glb_sphere.mesh.vertices) == len(painted.vertices)
    np.testing.assert_allclose(np.sort(glb_sphere.mesh.colours, axis=0),
                               np.sort(np.round(painted.colours * 255) / 255, axis=0))
    faced = trimesh.creation.box()
    faced.visual.face_colors = np.repeat([[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255],
                                          [255, 255, 0, 255], [0, 255, 255, 255],
                                          [255, 0, 255, 255]], 2, axis=0)
    faced.export(str(tmp_path / "faced.ply"))
    (box,) = wgshade.load_objects(str(tmp_path / "faced.ply"))
    assert len(box.mesh.vertices) == 24 or len(box.mesh.vertices) == 36
    np.testing.assert_allclose(box.mesh.colours[box.mesh.faces[:, 0]],
                               np.asarray(faced.visual.face_colors)[:, :3] / 255.0)
    image = renderer.render(frame([box], 96, 96), mode="flat")[..., :3].astype(int)
    covered = image.max(axis=-1) > 0
    hues = {tuple(np.sign(pixel - pixel.max() + 1)) for pixel in image[covered]}
    assert len(hues) >= 3                                       # three faces, three colours


def _bilinear(texels: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """WebGPU's linear filtering of an (H, W, 4) 8-bit texture at OBJ-convention `uv`,
    repeating: the independent reference for the sampler."""
    height, width = texels.shape[:2]
    x = uv[..., 0] * width - 0.5
    y = (1.0 - uv[..., 1]) * height - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    image = texels[..., :3].astype(np.float64) / 255.0

    def at(row: np.ndarray, column: np.ndarray) -> np.ndarray:
        return image[row % height, column % width]

    return ((1 - fy) * ((1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1))
            + fy * ((1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1)))


def _textured_quad_scene(mode: str) -> tuple[Scene, np.ndarray]:
    from scenes import quad_mesh, quad_scene

    quad = quad_mesh()
    uvs = 0.1 + 0.8 * (quad.vertices[:, :2] + 1.0) / 2.0     # clear of the wrapped border
    ramp = np.linspace(0.0, 1.0, 16)
    texels = np.zeros((16, 16, 3))
    texels[..., 0] = ramp[None, :]                           # red along u
    texels[..., 1] = ramp[::-1, None]                        # green along v (row 0 at the top)
    texels[..., 2] = 0.4
    material = replace(PLASTIC, texture=texels)
    scene = quad_scene(mode=mode)
    mesh = Mesh(quad.vertices, quad.faces, quad.normals, uvs=uvs)
    return replace(scene, objects=[Object(mesh, material)]), uvs


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_a_texture_scales_ambient_and_diffuse_per_pixel(renderer, mode):
    from wgshade.model.illumination import illuminate, to_pixels, view_vectors

    scene, uvs = _textured_quad_scene(mode)
    obj = scene.objects[0]
    hits = hits_for(scene)
    covered = hits.face >= 0
    face = np.maximum(hits.face, 0)
    corners = obj.mesh.faces[face]
    pixel_uv = np.sum(hits.weights[..., None] * uvs[corners], axis=-2)
    texel = _bilinear(obj.material.texture, pixel_uv)

    def model(points: np.ndarray, colours: np.ndarray | None) -> np.ndarray:
        shape = points.shape
        flat_points = points.reshape(-1, 3)
        return illuminate(flat_points, np.broadcast_to((0.0, 0.0, 1.0), flat_points.shape),
                          view_vectors(flat_points, scene.camera), obj.material, scene.lights,
                          scene.ambient, colours=None if colours is None
                          else colours.reshape(-1, 3)).reshape(shape)

    if mode == "phong":
        expected = model(hits.points, texel)
    else:
        # the model lit white and black where flat or Gouraud evaluates it, then per pixel
        # dark + texel * (lit - dark): exactly the model with the texel as surface colour
        if mode == "gouraud":
            points = obj.mesh.vertices[corners]
            weights = hits.weights[..., None]
            lit = np.sum(weights * model(points, None), axis=-2)
            dark = np.sum(weights * model(points, np.zeros(points.shape)), axis=-2)
        else:                                    # each triangle lit once, at its centroid
            centroids = obj.mesh.vertices[corners].mean(axis=-2)
            lit, dark = model(centroids, None), model(centroids, np.zeros(centroids.shape))
        expected = dark + texel * (lit - dark)
    image = renderer.render(scene)
    # inside the outline: a pixel centre on it is the ray caster's and not the rasteriser's
    padded = np.pad(covered, 1)
    inside = covered & padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
    assert_matches(image, to_pixels(expected), inside, tolerance=2)
    untextured = renderer.render(replace(scene, objects=[
        Object(obj.mesh, replace(obj.material, texture=None))]))
    assert np.abs(image.astype(int) - untextured.astype(int))[covered].max() > 40


def test_a_textured_obj_file_is_drawn_with_its_texture(renderer, tmp_path):
    from PIL import Image

    halves = np.zeros((8, 8, 3), np.uint8)
    halves[:, :4] = (230, 20, 20)                 # left half red, right half blue
    halves[:, 4:] = (20, 20, 230)
    quad = trimesh.Trimesh([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]],
                           [[0, 1, 2], [0, 2, 3]], process=False)
    quad.visual = trimesh.visual.TextureVisuals(uv=[[0, 0], [1, 0], [1, 1], [0, 1]],
                                                image=Image.fromarray(halves))
    quad.export(str(tmp_path / "halves.obj"))
    objects = wgshade.load_objects(str(tmp_path / "halves.obj"))
    scene = frame(objects, 96, 96, view="front")
    image = renderer.render(scene, mode="phong")[..., :3].astype(int)
    left, right = image[48, 20], image[48, 76]
    # trimesh writes Ks 0.4 Ns 1 with it: a broad white highlight over both halves
    assert left[0] > left[2] + 40 and right[2] > right[0] + 40


def test_textures_that_cannot_be_drawn_say_so(renderer):
    scene, _ = _textured_quad_scene("gouraud")
    with pytest.warns(SceneWarning, match="perspective interpolation only"):
        renderer.render(scene, interpolation="screen")
    obj = scene.objects[0]
    bare = Mesh(obj.mesh.vertices, obj.mesh.faces, obj.mesh.normals)
    with pytest.warns(SceneWarning, match="without texture coordinates"):
        image = renderer.render(replace(scene, objects=[Object(bare, obj.material)]))
    plain = renderer.render(replace(scene, objects=[
        Object(bare, replace(obj.material, texture=None))]))
    assert np.array_equal(image, plain)                        # its colours alone
    with pytest.raises(InputError, match="texture"):
        Material(texture=np.full((4, 4, 3), 2.0))
