"""The wire frame, and the notes' P0 triangle in Gouraud and Phong shading."""

from __future__ import annotations

import numpy as np
import trimesh
from reference import _project, raycast

from scenes import expected_intensity, expected_pixels, quad_scene
from wgshade.formats.rayfile import load_scene
from wgshade.resources import packaged_file
from wgshade.scene.camera import Camera
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene


def _distance_to_segments(points: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Distance (pixels) from each point (N, 2) to the nearest segment (S, 2)-(S, 2)."""
    d = ends - starts
    t = np.clip(np.einsum("nsk,sk->ns", points[:, None] - starts[None], d)
                / np.maximum(np.sum(d * d, axis=1), 1e-12), 0.0, 1.0)
    nearest = starts[None] + t[..., None] * d[None]
    return np.linalg.norm(points[:, None] - nearest, axis=-1).min(axis=1)


def _edges(faces: np.ndarray) -> np.ndarray:
    edges = np.sort(faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    return np.unique(edges, axis=0)


def _pixel_centres(width: int, height: int) -> np.ndarray:
    x, y = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    return np.stack([x.ravel(), y.ravel()], axis=1)


def test_wireframe_lights_edge_pixels_and_leaves_the_interior_background(renderer):
    scene = quad_scene(mode="wireframe")
    image = renderer.render(scene)
    mesh = scene.objects[0].mesh
    projected = _project(scene.camera, mesh.vertices.astype(np.float64))
    edges = _edges(mesh.faces)
    distance = _distance_to_segments(_pixel_centres(96, 96), projected[edges[:, 0]],
                                     projected[edges[:, 1]]).reshape(96, 96)
    inside = raycast(scene.camera, mesh.vertices, mesh.faces).face >= 0
    lit = image[..., :3].max(axis=-1) == 255
    # A centre exactly on the silhouette belongs to the mesh or not by the fill rule: skip it.
    on_edge = inside & (distance > 0.01) & (distance < 0.25)
    assert on_edge.sum() > 50 and lit[on_edge].all()
    assert not lit[distance > 2.0].any()


def test_hidden_edges_are_removed_unless_all_edges_is_asked_for(renderer):
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    mesh = Mesh(np.asarray(box.vertices), np.asarray(box.faces))
    camera = Camera(eye=(2.2, -3.0, 2.6), look=(0.0, 0.0, 0.0), fov=35.0, width=128, height=128)
    scene = Scene(objects=[Object(mesh, Material())], camera=camera)
    hidden = renderer.render(scene, mode="wireframe")
    every = renderer.render(scene, mode="wireframe", all_edges=True)
    vertices = mesh.vertices.astype(np.float64)
    # The corner that faces away from the eye, and the edges of the faces that the eye sees.
    towards_eye = np.asarray(camera.eye)
    far_corner = int(np.argmin(vertices @ towards_eye))
    normals = np.cross(vertices[mesh.faces[:, 1]] - vertices[mesh.faces[:, 0]],
                       vertices[mesh.faces[:, 2]] - vertices[mesh.faces[:, 0]])
    front = np.sum(normals * (towards_eye - vertices[mesh.faces[:, 0]]), axis=1) > 0
    projected = _project(camera, vertices)
    visible_edges = _edges(mesh.faces[front])
    corner_pixel = projected[far_corner]
    clearance = _distance_to_segments(corner_pixel[None], projected[visible_edges[:, 0]],
                                      projected[visible_edges[:, 1]])[0]
    assert clearance > 3.0, "the hidden corner must lie away from every visible edge"
    x, y = int(corner_pixel[0]), int(corner_pixel[1])
    assert every[y, x, :3].max() == 255
    assert hidden[y, x, :3].max() == 0
    assert (hidden[..., 0] == 255).sum() < (every[..., 0] == 255).sum()


def test_silhouettes_follow_the_eye_from_frame_to_frame(renderer):
    """The silhouette edges kept for one viewer are chosen again when the eye moves: each
    frame of an orbit there and back equals a fresh renderer's picture of that view."""
    from dataclasses import replace

    from wgshade.geometry.primitives import icosphere
    from wgshade.renderer import Renderer

    camera = Camera(eye=(0.0, -3.0, 1.0), look=(0.0, 0.0, 0.0), fov=40.0, width=96, height=96)
    scene = Scene(objects=[Object(icosphere(2), Material())], camera=camera)
    eyes = [(0.0, -3.0, 1.0), (2.5, -1.5, 1.0), (0.0, -3.0, 1.0), (-1.0, -2.0, 2.4)]
    frames = [renderer.render(replace(scene, camera=replace(camera, eye=eye)), mode="wireframe")
              for eye in eyes]
    assert not np.array_equal(frames[0], frames[1])
    for eye, frame in zip(eyes, frames):
        fresh = Renderer(device=renderer.device).render(
            replace(scene, camera=replace(camera, eye=eye)), mode="wireframe")
        assert np.array_equal(frame, fresh), eye


def _profile(image: np.ndarray, scene: Scene, samples: np.ndarray) -> tuple[np.ndarray, ...]:
    """Pixel rows and columns along P0 -> midpoint of P1P2, and the fraction s of each."""
    mesh = scene.objects[0].mesh
    p0, p1, p2 = mesh.vertices.astype(np.float64)
    points = p0 + samples[:, None] * ((p1 + p2) / 2.0 - p0)
    pixels = np.floor(_project(scene.camera, points)).astype(int)
    return pixels[:, 1], pixels[:, 0]


def test_p0_triangle_gouraud_averages_the_highlight_and_phong_keeps_it(renderer):
    scene = load_scene(str(packaged_file("scenes", "p0_triangle.ray")))
    mesh = scene.objects[0].mesh
    hits = raycast(scene.camera, mesh.vertices, mesh.faces)
    samples = np.linspace(0.04, 0.9, 40)
    rows, columns = _profile(np.zeros(1), scene, samples)
    assert (hits.face[rows, columns] == 0).all()
    profiles = {}
    for mode in ("gouraud", "phong"):
        image = renderer.render(scene, mode=mode)
        expected = expected_pixels(scene, hits, mode)
        measured = image[rows, columns, 0].astype(int)
        assert np.abs(measured - expected[rows, columns, 0].astype(int)).max() <= 1
        profiles[mode] = measured
    # Where along the line each falls half-way from its peak towards its far end.
    half = {}
    for mode, values in profiles.items():
        level = (values[0] + values[-1]) / 2.0
        half[mode] = samples[np.argmax(values < level)]
    # Gouraud: a straight ramp from P0's intensity to the far edge's (its half-way near 0.5).
    gouraud = profiles["gouraud"].astype(float)
    fit = np.polyval(np.polyfit(samples, gouraud, 1), samples)
    assert np.abs(gouraud - fit).max() <= 2.0
    assert 0.35 < half["gouraud"] < 0.6
    # Phong: the highlight stays concentrated at P0.
    assert half["phong"] < 0.5 * half["gouraud"]
    # And both rise to the same peak at P0, as the model at P0 says.
    at_p0 = expected_intensity(scene, hits, "phong")[rows[0], columns[0], 0]
    assert abs(profiles["phong"][0] - profiles["gouraud"][0]) <= 0.1 * 255 * at_p0 + 2
