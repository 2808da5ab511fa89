"""A radiosity solution shown: the scene's objects with their elements' radiosity as vertex or face colours, for the mode that draws them."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from wgshade.radiosity.elements import Solution, vertex_radiosity
from wgshade.scene.errors import InputError, SceneWarning
from wgshade.scene.objects import Mesh, Object, Scene


def _shown_meshes(solution: Solution, kind: str) -> list[tuple[Mesh, float]]:
    """Each object's elements' mesh coloured with the radiosity, per vertex and (for flat
    shading, which draws the same mesh) per element as its faces' colours; in "trace" less
    the lights' direct light, which the trace mode adds with exact shadows. The colours are
    divided by their scale (at least 1) to run 0..1."""
    if kind not in solution.shown:
        elements, shown = solution.elements, []
        shown_values = solution.radiosity - (solution.direct if kind == "trace" else 0.0)
        for mesh, faces_elements in zip(elements.meshes, elements.shown_from):
            values = shown_values[faces_elements]
            mesh = replace(mesh)
            # (a vertex's value is a mean of its elements': the elements' largest bounds both)
            scale = max(float(values.max(initial=0.0)), 1.0)
            mesh.colours = (vertex_radiosity(mesh, values) / scale).astype(np.float32)
            if kind != "trace":
                mesh.face_colours = (values / scale).astype(np.float32)
            shown.append((mesh, scale))
        solution.shown[kind] = shown
    return solution.shown[kind]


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
    objects = []
    for obj, (mesh, scale) in zip(scene.objects, _shown_meshes(solution, kind)):
        with warnings.catch_warnings():   # an ambient "colour" above 1: a scale, here
            warnings.simplefilter("ignore", SceneWarning)
            material = replace(obj.material, ambient=(scale, scale, scale), texture=None,
                               diffuse=obj.material.diffuse if kind == "trace"
                               else (0.0, 0.0, 0.0))
        objects.append(Object(mesh, material, cull=obj.cull))
    return replace(scene, objects=objects)
