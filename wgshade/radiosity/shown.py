"""A radiosity solution shown: the scene's objects with their elements' radiosity as vertex or face colours, for the mode that draws them. A two-sided surface shows the side the camera sees it from (each patch is flat: the side the raster draws)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from wgshade.radiosity.elements import Solution, vertex_radiosity
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError, SceneWarning
from wgshade.scene.objects import Mesh, Object, Scene


@dataclass
class Shown:
    """An object's elements' mesh with the solution of each side: per face (sides, F, 3) and
    per vertex (sides, V, 3), divided by the scale (at least 1) that brings both to 0..1;
    a one-sided object has its front's alone."""

    mesh: Mesh
    faces: np.ndarray
    vertices: np.ndarray
    scale: float


def _shown(solution: Solution, kind: str) -> list[Shown]:
    """Each object's elements' mesh and its sides' radiosity, per vertex and (for flat
    shading, which draws the same mesh) per element; in "trace" less the lights' direct
    light, which the trace mode adds with exact shadows. Made once for each kind."""
    if kind not in solution.shown:
        elements, shown = solution.elements, []
        shown_values = solution.radiosity - (solution.direct if kind == "trace" else 0.0)
        for index, (mesh, faces_elements) in enumerate(zip(elements.meshes,
                                                           elements.shown_from)):
            values = [shown_values[faces_elements]]
            if elements.two_sided[index]:
                values.append(elements.back_values(shown_values, faces_elements))
            sides = np.stack(values)
            # (a vertex's value is a mean of its elements': the elements' largest bounds both)
            scale = max(float(sides.max(initial=0.0)), 1.0)
            vertices = np.stack([vertex_radiosity(mesh, side) for side in sides])
            shown.append(Shown(mesh, (sides / scale).astype(np.float32),
                               (vertices / scale).astype(np.float32), scale))
        solution.shown[kind] = shown
    return solution.shown[kind]


def seen_from_behind(solution: Solution, camera: Camera) -> np.ndarray:
    """(front patches,) whether the camera sees each patch of a two-sided object from behind
    its plane (as the raster tells a back face: the patch is flat)."""
    elements = solution.elements
    fronts = len(elements.patch_areas) - len(elements.twins)
    normals, corners = elements.patch_normals[:fronts], elements.patch_corners[:fronts, 0]
    viewer = camera.towards_viewer()
    facing = normals @ viewer[:3] - np.einsum("pc,pc->p", normals, corners) * viewer[3]
    objects = np.repeat(np.arange(len(elements.meshes)), np.diff(elements.patch_starts))
    return (facing < 0.0) & elements.two_sided[objects]


def _drawn_mesh(shown: Shown, behind: np.ndarray, flat: bool) -> Mesh:
    """The mesh coloured with the side each face is seen from (`behind`, per face): where
    both are seen, the faces seen from behind take copies of their vertices, coloured with
    the back's values."""
    side = behind.astype(np.intp)
    mesh = replace(shown.mesh)
    if behind.any() and not behind.all():
        count = len(mesh.vertices)
        mesh = replace(mesh, vertices=np.concatenate([mesh.vertices, mesh.vertices]),
                       faces=mesh.faces + count * side[:, None],
                       normals=None if mesh.normals is None
                       else np.concatenate([mesh.normals, mesh.normals]))
        mesh.colours = np.concatenate(list(shown.vertices))
    else:
        mesh.colours = shown.vertices[side[0] if len(side) else 0]
    if flat:
        mesh.face_colours = shown.faces[side, np.arange(len(side))]
    return mesh


def radiosity_scene(scene: Scene, solution: Solution, mode: str) -> Scene:
    """The scene drawn from the solution: each object its elements' mesh, coloured with the
    radiosity (per vertex, or per element in flat shading), and a material whose ambient
    colour scales that colour back and whose diffuse colour is 0: the solution is the
    point's whole diffuse light, and the lights add their highlights. In the trace mode (the
    hybrid) the colour leaves out the lights' direct light and the diffuse colour stays: the
    rays add the lights' direct light with exact shadows, highlights, mirrors and glass."""
    if mode == "wireframe":
        raise InputError("radiosity is shown in flat, gouraud, phong or trace shading, not "
                         "the wire frame")
    kind = "trace" if mode == "trace" else "shown"
    elements = solution.elements
    behind = seen_from_behind(solution, scene.camera)
    objects = []
    for obj, shown, faces_elements in zip(scene.objects, _shown(solution, kind),
                                          elements.shown_from):
        mesh = _drawn_mesh(shown, behind[elements.patch_of[faces_elements]], kind != "trace")
        scale = shown.scale
        with warnings.catch_warnings():   # an ambient "colour" above 1: a scale, here
            warnings.simplefilter("ignore", SceneWarning)
            material = replace(obj.material, ambient=(scale, scale, scale), texture=None,
                               diffuse=obj.material.diffuse if kind == "trace"
                               else (0.0, 0.0, 0.0))
        objects.append(Object(mesh, material, cull=obj.cull))
    return replace(scene, objects=objects)
