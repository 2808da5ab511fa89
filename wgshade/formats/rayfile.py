"""Rayshade's scene language (the subset a rasteriser can draw) and the notes' extensions.

Every error names file:line:column. Expressions are evaluated here, by a small evaluator of
numbers, names, + - * / ^ % and a few functions: nothing in a scene file runs code, and the
only files read are the ones it names as includes and meshes.
"""

from __future__ import annotations

import os
import warnings
from dataclasses import replace

import numpy as np

from wgshade.formats.rayshade.language import (
    DEFAULT_SURFACE,
    RAYSHADE_EPSILON,
    FileSolid,
    Tessellation,
)
from wgshade.formats.rayshade.parser import SceneParser
from wgshade.formats.rayshade.tokens import SceneFileWarning, tokenize
from wgshade.geometry import primitives
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Object, Scene
from wgshade.scene.options import RenderOptions
from wgshade.scene.shapes import plane_shape
from wgshade.scene.textures import SolidTexture

KEEP_FILE_CREASE = "file"


def parse_scene(text: str, file: str = "<scene>",
                tessellation: Tessellation | None = None,
                crease: float | None | str = KEEP_FILE_CREASE,
                mode: str | None = None) -> Scene:
    """A Scene from the text of a .ray file (`file` names it in errors, and anchors includes).
    A `tessellation` or `crease` (degrees, or None for none) given here overrides the file's
    own statement; `mode`, the shading mode it will be drawn in where not the file's own,
    only tells what to warn of."""
    state = SceneParser(tokenize(text, file), file, tessellation).parse()
    if crease != KEEP_FILE_CREASE:
        state.crease = crease  # type: ignore[assignment]
    try:
        camera = Camera(**state.camera)  # type: ignore[arg-type]
    except InputError as error:
        # (the statement the error is of: the eye, look point and up, or the fov)
        posed = any(word in str(error) for word in ("eye", "look", "up vector"))
        token = state.camera_token if posed else state.fov_token
        where = token.where() if token is not None else file
        raise InputError(f"{where}: {error}") from None
    meshes = [part.mesh for part in state.parts if part.mesh is not None]
    low, high = (np.min([mesh.vertices.min(axis=0) for mesh in meshes], axis=0),
                 np.max([mesh.vertices.max(axis=0) for mesh in meshes], axis=0)) \
        if meshes else (np.zeros(3), np.zeros(3))
    reach = float(np.linalg.norm(high - low) + np.linalg.norm(np.subtract(camera.eye, low)))
    objects = []
    for part in state.parts:
        if part.plane is not None:
            # (1000 times the scene's own reach: a small scene's plane is no larger than
            # its rasteriser can draw edge to edge)
            mesh = primitives.plane(*part.plane, 1000.0 * (reach if reach > 0.0 else 1.0))
            mesh.shape = plane_shape(*part.plane)
        else:
            assert part.mesh is not None
            mesh = part.mesh
        if state.averaged_normals or (mesh.normals is None and state.crease is not None):
            # the notes' interpolated normals (not the surface's own), within the crease angle
            mesh = mesh.with_normals(None, state.crease)
        objects.append(Object(mesh, textured_surface(part.surface or DEFAULT_SURFACE,
                                                     part.textures)))
    leaves: dict[FileSolid, dict[int, int]] = {}   # each solid's leaves' objects
    for index, part in enumerate(state.parts):
        if part.solid is not None:
            leaves.setdefault(part.solid, {})[part.leaf] = index
    solids = [solid.shape.renumbered(mapping) for solid, mapping in leaves.items()]
    # Rayshade's default light where a scene has none, but for radiosity with emitters,
    # which light the scene themselves
    lit_by_emitters = state.options.get("radiosity") and any(
        max(obj.material.emit) > 0.0 for obj in objects)
    lights = state.lights or ([] if lit_by_emitters else [Light.directional((1.0, -1.0, 1.0))])
    drawn_in = mode or state.options.get("mode", "phong")
    if drawn_in != "trace" and state.reflect_token is not None:
        warnings.warn(f"{state.reflect_token.where()}: 'reflect' is drawn in the trace mode "
                      "only (a rasteriser casts no reflected rays)", SceneFileWarning,
                      stacklevel=2)
    if drawn_in != "trace" and state.transp_token is not None:
        warnings.warn(f"{state.transp_token.where()}: 'transp' (transparency and refraction) "
                      "is drawn in the trace mode only", SceneFileWarning, stacklevel=2)
    if drawn_in != "trace" and state.see_through_texture is not None:
        warnings.warn(f"{state.see_through_texture.where()}: texture "
                      f"'{state.see_through_texture.text}' lets light through in the trace mode "
                      "only: the raster modes draw its colours on an opaque surface",
                      SceneFileWarning, stacklevel=2)
    if drawn_in != "trace" and state.csg_token is not None:
        warnings.warn(f"{state.csg_token.where()}: CSG '{state.csg_token.text}' is drawn "
                      "exactly in the trace mode only; the raster modes draw the union of its "
                      "objects", SceneFileWarning, stacklevel=2)
    if drawn_in != "trace" and len(objects) >= 2 and any(light.shadows for light in lights) \
            and not state.options.get("radiosity"):
        where = state.shadow_token.where() if state.shadow_token is not None else file
        warnings.warn(f"{where}: shadows are drawn in the trace mode only (a rasteriser casts "
                      "no shadow rays; 'noshadow' after a light turns its shadows off)",
                      SceneFileWarning, stacklevel=2)
    try:
        options = RenderOptions(**state.options)  # type: ignore[arg-type]
    except InputError as error:
        raise InputError(f"{file}: {error}") from None
    if state.soft_light_token is not None and (drawn_in != "trace" or options.samples < 2):
        warnings.warn(f"{state.soft_light_token.where()}: an extended light is drawn soft in "
                      "the trace mode, with several samples a pixel ('sample N', --samples N); "
                      "here as a point light at its centre", SceneFileWarning, stacklevel=2)
    if not objects:   # (Rayshade: "Nothing to be rendered")
        warnings.warn(f"{file}: the scene has no objects: its picture is the background",
                      SceneFileWarning, stacklevel=2)
    if camera.aperture > 0.0 and (drawn_in != "trace" or options.samples < 2):
        warnings.warn(f"{file}: depth of field ('aperture') is drawn in the trace mode, with "
                      "several samples a pixel ('sample N', --samples N); here the picture is "
                      "in focus", SceneFileWarning, stacklevel=2)
    if state.atmosphere_token is not None and drawn_in not in ("trace", "phong"):
        warnings.warn(f"{state.atmosphere_token.where()}: 'atmosphere' (fog, mist, fogdeck) is "
                      "drawn in the trace mode and Phong shading only", SceneFileWarning,
                      stacklevel=2)
    return Scene(objects=objects, lights=lights, camera=camera, ambient=state.ambient,
                 background=state.background, options=options, solids=solids,
                 atmosphere=state.atmosphere)


def rayshade_surface(surface: Material) -> Material:
    """The material as Rayshade shades it: no highlight at all where specpow is (nearly) 0,
    where the API's cos^0 would add the whole specular colour wherever the cosine is > 0."""
    if surface.specpow < RAYSHADE_EPSILON:
        return replace(surface, specular=(0.0, 0.0, 0.0))
    return surface


def textured_surface(surface: Material, textures: tuple[SolidTexture, ...]) -> Material:
    """The part's surface as Rayshade shades it, with the textures written after it and its
    containers (a checker's surface as Rayshade shades it too)."""
    if not textures:
        return rayshade_surface(surface)
    shaded = tuple(replace(texture, surface=rayshade_surface(texture.surface))
                   if texture.surface is not None else texture for texture in textures)
    return replace(rayshade_surface(surface), textures=surface.textures + shaded)


def load_scene(path: str, tessellation: Tessellation | None = None,
               crease: float | None | str = KEEP_FILE_CREASE, mode: str | None = None) -> Scene:
    """A Scene from a .ray file."""
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, not a scene file")
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such scene file")
    try:
        with open(path, encoding="utf-8", errors="replace") as stream:
            text = stream.read()
    except OSError as error:
        raise InputError(f"{path}: cannot read scene file ({error.strerror})") from None
    return parse_scene(text, path, tessellation, crease, mode)
