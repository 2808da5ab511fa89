"""Normals, mesh checks and loading, against direct computations."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

from wgshade.formats.meshes import load_mesh_file
from wgshade.geometry.mesh import (
    GeometryWarning,
    averaged_vertex_normals,
    face_cross_products,
    face_normals,
    is_closed,
)
from wgshade.geometry.primitives import icosphere
from wgshade.geometry.refine import pn_triangles, split_at_midpoints, split_t_junctions
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Mesh


def test_averaged_vertex_normals_are_the_normalised_sum_of_face_normals():
    mesh = trimesh.creation.box()
    vertices, faces = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    computed = averaged_vertex_normals(vertices, faces)
    for vertex in range(len(vertices)):
        total = np.zeros(3)
        for face in faces:
            if vertex in face:
                a, b, c = vertices[face]
                n = np.cross(b - a, c - a)
                total += n / np.linalg.norm(n)
        np.testing.assert_allclose(computed[vertex], total / np.linalg.norm(total), atol=1e-6)


def test_face_normals_follow_the_winding():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    np.testing.assert_allclose(face_normals(vertices, np.array([[0, 1, 2]])), [[0, 0, 1]])
    np.testing.assert_allclose(face_normals(vertices, np.array([[0, 2, 1]])), [[0, 0, -1]])


def test_closed_meshes_are_recognised():
    sphere = trimesh.creation.icosphere(2)
    assert is_closed(np.asarray(sphere.faces), np.asarray(sphere.vertices))
    open_faces = np.asarray(sphere.faces)[1:]
    assert not is_closed(open_faces, np.asarray(sphere.vertices))
    inside_out = np.asarray(sphere.faces)[:, ::-1]
    assert not is_closed(inside_out, np.asarray(sphere.vertices))


def test_degenerate_faces_are_dropped_with_a_warning():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = Mesh(vertices, np.array([[0, 1, 2], [0, 1, 3]]))
    assert len(mesh.faces) == 1
    assert any(issubclass(w.category, GeometryWarning) for w in caught)


@pytest.mark.parametrize("faces", [np.array([[0, 1, 5]]), np.array([[0, -1, 2]]),
                                   np.zeros((0, 3), int)])
def test_bad_faces_are_refused(faces):
    with pytest.raises(InputError):
        Mesh(np.eye(3), faces)


def test_zero_normals_are_repaired():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    with warnings.catch_warnings(record=True):
        warnings.simplefilter("always")
        mesh = Mesh(vertices, np.array([[0, 1, 2]]), np.zeros((3, 3)))
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1], (3, 1)))


def test_loading_keeps_the_file_normals(tmp_path):
    sphere = trimesh.creation.icosphere(2)
    path = tmp_path / "sphere.obj"
    sphere.export(str(path), include_normals=True)
    mesh = load_mesh_file(str(path))
    assert mesh.normals is not None
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-5)
    bare = tmp_path / "bare.stl"
    sphere.export(str(bare))
    assert load_mesh_file(str(bare)).normals is None


def test_camera_rejects_impossible_setups():
    with pytest.raises(InputError):
        Camera(eye=(0, 0, 0), look=(0, 0, 0))
    with pytest.raises(InputError):
        Camera(eye=(0, 0, 0), look=(0, 0, 1), up=(0, 0, 1))
    with pytest.raises(InputError):
        Camera(width=0)


def test_view_projection_puts_pixel_centres_where_the_rays_go():
    camera = Camera(eye=(1.0, -5.0, 2.0), look=(0.2, 0.1, -0.3), fov=50.0, width=40, height=30)
    origin, directions = camera.pixel_rays()
    points = origin + 3.0 * directions
    clip = np.concatenate([points, np.ones(points.shape[:-1] + (1,))], axis=-1) @ \
        camera.view_projection(0.1).T
    ndc = clip[..., :2] / clip[..., 3:]
    x = (ndc[..., 0] + 1) / 2 * camera.width
    y = (1 - ndc[..., 1]) / 2 * camera.height
    np.testing.assert_allclose(x, np.broadcast_to(np.arange(40)[None, :] + 0.5, x.shape), atol=1e-9)
    np.testing.assert_allclose(y, np.broadcast_to(np.arange(30)[:, None] + 0.5, y.shape), atol=1e-9)
    depth = clip[..., 2] / clip[..., 3]
    assert np.all((depth > 0) & (depth < 1))


def test_unreferenced_and_non_manifold_meshes_render(renderer):
    from wgshade.scene.lights import Light
    from wgshade.scene.objects import Object, Scene

    # Three faces on one edge (non-manifold), plus an unused vertex at NaN.
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1],
                         [np.nan, 0, 0]], float)
    faces = np.array([[0, 1, 2], [1, 0, 3], [0, 1, 4]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mesh = Mesh(vertices, faces)
    assert len(mesh.vertices) == 5 and any("no face uses" in str(w.message) for w in caught)
    assert not is_closed(mesh.faces, mesh.vertices)
    scene = Scene(objects=[Object(mesh)], lights=[Light.point((1, -2, 3))],
                  camera=Camera(eye=(2, -3, 2), look=(0.3, 0, 0.3), width=64, height=64))
    for mode in ("wireframe", "flat", "gouraud", "phong"):
        image = renderer.render(scene, mode=mode, normalise="frame")
        assert image[..., :3].max() == 255  # a NaN would have made the peak NaN, all black


def test_pn_triangles_keep_the_corners_and_closedness_and_bend_faces_onto_the_sphere():
    coarse = icosphere(1)   # normals from the implicit surface: radial
    flat = pn_triangles(coarse, 1)
    assert len(flat.faces) == len(coarse.faces)
    np.testing.assert_allclose(np.sort(flat.vertices, axis=0), np.sort(coarse.vertices, axis=0),
                               atol=1e-12)
    curved = pn_triangles(coarse, 6)
    assert len(curved.faces) == 36 * len(coarse.faces)
    assert is_closed(curved.faces, curved.vertices)
    # every old corner is still a vertex
    nearest = np.min(np.linalg.norm(coarse.vertices[:, None] - curved.vertices[None], axis=-1),
                     axis=1)
    assert nearest.max() < 1e-9
    # the flat faces sag 6.6% inside the unit sphere at their centres, the curved ones < 1%
    flat_sag = 1.0 - np.linalg.norm(coarse.vertices[coarse.faces].mean(axis=1), axis=1).min()
    curved_radius = np.linalg.norm(curved.vertices[curved.faces].mean(axis=1), axis=1)
    assert flat_sag > 0.06 and np.abs(1.0 - curved_radius).max() < 0.01
    assert np.all(np.sum(curved.normals * curved.vertices, axis=1) > 0.99)


def test_splitting_t_junctions_gives_the_undivided_neighbour_the_vertex():
    # a square (0, 1, 2, 3) beside two halves that share vertex 4, on the square's edge 1-2
    vertices = np.array([[-1, 0, 0], [0, 0, 0], [0, 2, 0], [-1, 2, 0], [0, 1, 0],
                         [1, 0, 0], [1, 1, 0], [1, 2, 0]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [1, 5, 6], [1, 6, 4], [4, 6, 7], [4, 7, 2]])
    mesh = split_t_junctions(Mesh(vertices, faces))
    assert len(mesh.faces) == 7
    edges = {tuple(sorted((int(f[k]), int(f[(k + 1) % 3])))) for f in mesh.faces for k in range(3)}
    assert (1, 2) not in edges and {(1, 4), (2, 4)} <= edges
    # the same area: the split faces cover the square once
    assert np.isclose(np.linalg.norm(face_cross_products(vertices, mesh.faces), axis=1).sum() / 2,
                      4.0)
    off = vertices.copy()
    off[4, 0] = 0.01        # a little off the edge: snapped by a tolerance that reaches it
    assert len(split_t_junctions(Mesh(off, faces)).faces) == 6
    assert len(split_t_junctions(Mesh(off, faces), 0.01).faces) == 7


def test_splitting_at_midpoints_closes_the_t_junction_and_keeps_each_faces_origin():
    # the same square beside its two halves: split at the midpoint 4 of its edge 1-2, each
    # piece said to come from the face it was cut from
    vertices = np.array([[-1, 0, 0], [0, 0, 0], [0, 2, 0], [-1, 2, 0], [0, 1, 0],
                         [1, 0, 0], [1, 1, 0], [1, 2, 0]], float)
    faces = np.array([[0, 1, 2], [0, 2, 3], [1, 5, 6], [1, 6, 4], [4, 6, 7], [4, 7, 2]])
    mesh, origins = split_at_midpoints(Mesh(vertices, faces))
    assert len(mesh.faces) == 7 and sorted(origins.tolist()) == [0, 0, 1, 2, 3, 4, 5]
    edges = {tuple(sorted((int(f[k]), int(f[(k + 1) % 3])))) for f in mesh.faces for k in range(3)}
    assert (1, 2) not in edges and {(1, 4), (2, 4)} <= edges
    assert np.isclose(np.linalg.norm(face_cross_products(vertices, mesh.faces), axis=1).sum() / 2,
                      4.0)
    # a crease: a second vertex at the midpoint with the other side's normal; the split takes
    # the one whose normal agrees with the edge's
    normals = np.tile([0.0, 0.0, 1.0], (9, 1))
    normals[8] = (1.0, 0.0, 0.0)
    mesh, origins = split_at_midpoints(Mesh(np.concatenate([vertices, vertices[4:5]]), faces,
                                            normals))
    assert 4 in mesh.faces[origins == 0] and 8 not in mesh.faces


def test_a_pointed_cone_is_a_fan_of_whole_triangles_with_no_warning():
    """A cone with a radius of 0 at one end: each segment a triangle to the tip, where quads
    to a ring of one point left a zero-area triangle each to be dropped with a warning."""
    import math
    import warnings

    from wgshade.formats.rayfile import parse_scene

    for statement, (radius, height) in (("cone 1 0 0 0  0 0 0 2", (1.0, 2.0)),
                                        ("cone 0 0 0 0  1.5 0 0 3", (1.5, 3.0))):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            mesh = parse_scene(statement).objects[0].mesh
        corners = mesh.vertices[mesh.faces]
        areas = 0.5 * np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0],
                                              corners[:, 2] - corners[:, 0]), axis=1)
        assert areas.min() > 0.0
        lateral = math.pi * radius * math.hypot(radius, height)
        assert 0.99 * lateral < areas.sum() <= lateral, (areas.sum(), lateral)
