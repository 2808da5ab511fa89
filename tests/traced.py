"""The trace mode's shadows by an independent numpy ray tracer: which points see each light,
by brute force over every triangle, and the model lit by those alone."""

from __future__ import annotations

import numpy as np
from reference import raycast, same_within

from wgshade.geometry.mesh import vertex_normals
from wgshade.geometry.primitives import box, icosphere
from wgshade.model.illumination import illuminate, normalise, to_pixels, view_vectors
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Object, Scene

BALL = Material(ambient=(0.1, 0.05, 0.05), diffuse=(0.8, 0.3, 0.2), specular=(0.5, 0.5, 0.5),
                specpow=20.0)
FLOOR = Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.7, 0.7), specular=(0.0, 0.0, 0.0))


def ball_on_floor(lights: list[Light], floor: Material = FLOOR, size: int = 96) -> Scene:
    return Scene(objects=[Object(icosphere(2, 0.8, (0.0, 0.0, 0.8)), BALL),
                          Object(box(np.array([-3.0, -3.0, -0.1]), np.array([3.0, 3.0, 0.0])),
                                 floor)],
                 lights=lights,
                 camera=Camera(eye=(0.5, -6.0, 3.5), look=(0.0, 0.0, 0.4), fov=50.0,
                               width=size, height=size * 3 // 4))


def sees_light(points: np.ndarray, normals: np.ndarray, light: Light, vertices: np.ndarray,
               faces: np.ndarray, offset: float) -> np.ndarray:
    """1 where the segment from each point (moved off its surface) to the light crosses no
    triangle, by testing every triangle."""
    if light.position is None:
        direction = np.broadcast_to(np.asarray(light.direction), points.shape)
        reach = np.full(len(points), 1e20)
    else:
        towards = np.asarray(light.position) - points
        reach = np.linalg.norm(towards, axis=-1)
        direction = towards / reach[:, None]
    side = np.where(np.sum(normals * direction, axis=-1, keepdims=True) >= 0, normals, -normals)
    distance, _, _ = nearest(points + side * offset, direction, vertices, faces)
    blocked = distance < reach - 2 * offset
    return (~blocked).astype(float)


def traced_reference(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Expected pixels, a mask of pixels away from edges and shadow edges, and each light's
    visibility per pixel."""
    meshes = [obj.mesh for obj in scene.objects]
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes])
    first_faces = np.cumsum([0] + [len(m.faces) for m in meshes])
    vertices = np.concatenate([m.vertices for m in meshes]).astype(np.float64)
    faces = np.concatenate([m.faces + o for m, o in zip(meshes, offsets)])
    hits = raycast(scene.camera, vertices, faces)
    hit = hits.face >= 0
    obj = np.where(hit, np.searchsorted(first_faces, hits.face, side="right") - 1, -1)
    smooth = np.concatenate([vertex_normals(m) for m in meshes]).astype(np.float64)
    normal = normalise(np.sum(hits.weights[..., None] * smooth[faces[np.maximum(hits.face, 0)]],
                              axis=-2))
    diagonal = np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0))
    points, normals = hits.points[hit], normal[hit]
    visible = [sees_light(points, normals, light, vertices, faces, 1e-4 * diagonal)
               for light in scene.lights]
    expected = np.zeros(hits.face.shape + (3,))
    views = view_vectors(points, scene.camera, scene.options.viewer)
    for index, item in enumerate(scene.objects):
        mine = obj[hit] == index
        light_masks = [v[mine] for v in visible]
        expected[np.flatnonzero(hit.ravel())[mine] // hit.shape[1],
                 np.flatnonzero(hit.ravel())[mine] % hit.shape[1]] = illuminate(
            points[mine], normals[mine], views[mine], item.material, scene.lights,
            scene.ambient, scene.options.specular, scene.options.power,
            visibility=light_masks if item.material.shadowed else None)
    visibility = np.zeros((len(scene.lights),) + hit.shape)
    for index, v in enumerate(visible):
        visibility[index][hit] = v
    keep = same_within(obj) & hit
    for v in visibility:
        keep &= same_within((v * 2).astype(int))
    return to_pixels(expected), keep, visibility


def nearest(origins: np.ndarray, directions: np.ndarray, vertices: np.ndarray,
            faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, face, (u, v)) of the nearest triangle on each ray (N rays), by testing them all;
    face -1 where a ray meets none."""
    best = np.full(len(origins), np.inf)
    face = np.full(len(origins), -1)
    weights = np.zeros((len(origins), 2))
    for index, (a, b, c) in enumerate(vertices[faces]):
        edge1, edge2 = b - a, c - a
        p = np.cross(directions, edge2)
        det = p @ edge1
        with np.errstate(divide="ignore", invalid="ignore"):
            s = origins - a
            u = np.sum(p * s, axis=-1) / det
            q = np.cross(s, edge1)
            v = np.sum(directions * q, axis=-1) / det
            t = (q @ edge2) / det
        hit = (np.abs(det) > 1e-12) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < best)
        best = np.where(hit, t, best)
        face = np.where(hit, index, face)
        weights[hit] = np.stack([u, v], axis=-1)[hit]
    return best, face, weights
