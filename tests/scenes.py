"""Small test scenes, and the reference pixel values that wgshade.model.illumination predicts for them."""

from __future__ import annotations

import numpy as np
from reference import Hits, raycast

from wgshade.geometry.mesh import face_normals, vertex_normals
from wgshade.geometry.primitives import icosphere
from wgshade.model.illumination import illuminate, normalise, to_pixels, view_vectors
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.options import RenderOptions

PLASTIC = Material(ambient=(0.05, 0.08, 0.1), diffuse=(0.6, 0.4, 0.3), specular=(0.5, 0.6, 0.7),
                   specpow=12.0)


def quad_mesh() -> Mesh:
    vertices = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
    return Mesh(vertices, np.array([[0, 1, 2], [0, 2, 3]]), np.tile([0.0, 0.0, 1.0], (4, 1)))


def quad_scene(lights: list[Light] | None = None, size: int = 96, **options: object) -> Scene:
    return Scene(
        objects=[Object(quad_mesh(), PLASTIC)],
        lights=lights if lights is not None else [Light.point((0.5, -0.4, 1.2))],
        camera=Camera(eye=(0.3, -2.4, 2.2), look=(0.0, 0.0, 0.0), fov=55.0,
                      width=size, height=size),
        ambient=(1.0, 1.0, 1.0),
        options=RenderOptions(**options),  # type: ignore[arg-type]
    )


def sphere_scene(lights: list[Light] | None = None, size: int = 96, subdivisions: int = 2,
                 **options: object) -> Scene:
    return Scene(
        objects=[Object(icosphere(subdivisions), PLASTIC)],
        lights=lights if lights is not None else [
            Light.point((2.0, -3.0, 3.0), (0.9, 0.8, 0.7)),
            Light.directional((-1.0, -0.5, 0.4), (0.2, 0.3, 0.5))],
        camera=Camera(eye=(0.0, -4.0, 1.0), look=(0.0, 0.0, 0.0), fov=38.0,
                      width=size, height=size),
        options=RenderOptions(**options),  # type: ignore[arg-type]
    )


def hits_for(scene: Scene) -> Hits:
    mesh = scene.objects[0].mesh
    return raycast(scene.camera, mesh.vertices, mesh.faces)


def _model(scene: Scene, points: np.ndarray, normals: np.ndarray,
           colours: np.ndarray | None = None) -> np.ndarray:
    options = scene.options
    views = view_vectors(points, scene.camera, options.viewer)
    limit = 1.0 / len(scene.lights) if options.normalise == "clamp" and scene.lights else None
    return illuminate(points, normals, views, scene.objects[0].material, scene.lights,
                      scene.ambient, options.specular, options.power, light_limit=limit,
                      colours=colours, model=options.model, fresnel_model=options.fresnel,
                      radiosity=options.radiosity)


def _facing(normals: np.ndarray, hits: Hits, scene: Scene, faces: np.ndarray) -> np.ndarray:
    """Turn normals to the side of the face that the eye sees (two-sided lighting)."""
    mesh = scene.objects[0].mesh
    geometric = face_normals(mesh.vertices, mesh.faces)[np.maximum(hits.face, 0)]
    if scene.camera.orthographic:  # the viewer at infinity, along the view axis
        towards_eye = -scene.camera.basis()[2]
    else:
        towards_eye = np.asarray(scene.camera.eye) - hits.points
    sign = np.where(np.sum(geometric * towards_eye, axis=-1) >= 0, 1.0, -1.0)
    return normals * sign[..., None]


def expected_intensity(scene: Scene, hits: Hits, mode: str) -> np.ndarray:
    """Linear intensity per pixel, as the notes' model predicts for `mode`."""
    mesh = scene.objects[0].mesh
    faces = mesh.faces
    face = np.maximum(hits.face, 0)
    weights = hits.screen_weights if scene.options.interpolation == "screen" else hits.weights
    colours = mesh.colours  # None: white
    if mode == "flat":
        corners = mesh.vertices[faces].astype(np.float64)
        centroids = corners.mean(axis=1)
        normals = face_normals(mesh.vertices, faces)
        face_colours = mesh.face_colours if mesh.face_colours is not None else (
            None if colours is None else colours[faces].mean(axis=1))
        per_face = _model(scene, centroids, normals, face_colours)
        back = _model(scene, centroids, -normals, face_colours)
        flip = _facing(np.ones(hits.face.shape + (1,)), hits, scene, faces)[..., 0] < 0
        return np.where(flip[..., None], back[face], per_face[face])
    vertex_normal = vertex_normals(mesh).astype(np.float64)
    if mode == "gouraud":
        vertices = mesh.vertices.astype(np.float64)
        front = _model(scene, vertices, vertex_normal, colours)
        back = _model(scene, vertices, -vertex_normal, colours)
        flip = _facing(np.ones(hits.face.shape + (1,)), hits, scene, faces)[..., 0] < 0
        colours = np.where(flip[..., None, None], back[faces[face]], front[faces[face]])
        return np.sum(weights[..., None] * colours, axis=-2)
    if mode == "phong":
        normal = normalise(np.sum(weights[..., None] * vertex_normal[faces[face]], axis=-2))
        normal = _facing(normal, hits, scene, faces)
        if scene.options.interpolation == "screen":
            points = np.sum(weights[..., None] * mesh.vertices[faces[face]].astype(np.float64),
                            axis=-2)
        else:
            points = hits.points
        pixel_colours = None if colours is None else np.sum(
            weights[..., None] * colours[faces[face]], axis=-2)
        return _model(scene, points, normal, pixel_colours)
    raise ValueError(mode)


def expected_pixels(scene: Scene, hits: Hits, mode: str) -> np.ndarray:
    return to_pixels(expected_intensity(scene, hits, mode), scene.options.gamma)


def assert_matches(image: np.ndarray, expected: np.ndarray, mask: np.ndarray,
                   tolerance: int = 1) -> None:
    assert mask.sum() > 100, "the comparison needs pixels to compare"
    difference = np.abs(image[..., :3].astype(int) - expected.astype(int))[mask]
    worst = int(difference.max())
    assert worst <= tolerance, (f"{int((difference > tolerance).any(axis=-1).sum())} of "
                                f"{int(mask.sum())} pixels differ by more than {tolerance} "
                                f"(worst {worst})")
