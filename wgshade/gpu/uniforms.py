"""The uniforms a frame writes, packed from the scene: the lights, the materials, the frame (its
camera, window and settings) and the output pass's. Plain numpy: what the passes bind."""

from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from wgshade.gpu import layout
from wgshade.gpu.geometry import Draw, SceneGeometry
from wgshade.gpu.kept import KeptByIdentity
from wgshade.gpu.layout import LIGHT_KINDS, MATERIAL_STRIDE, MAX_DEFERRED_OBJECTS, MAX_LIGHTS
from wgshade.gpu.shaders import Model, light_capacity
from wgshade.gpu.solid_textures import texture_data, texture_floats, texture_kinds, texture_starts
from wgshade.model.illumination import power_table
from wgshade.model.textures import texture_surfaces
from wgshade.scene.atmosphere import Atmosphere
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError
from wgshade.scene.materials import Material
from wgshade.scene.objects import Scene
from wgshade.scene.options import RenderOptions
from wgshade.trace.offsets import RAY_OFFSET_SHARE

if TYPE_CHECKING:
    from wgshade.gpu.context import GpuContext

# The near plane when geometry reaches the eye's plane, as a fraction of the farthest depth.
# Depth is reversed floating point (near / distance): its precision is relative at every
# distance, so a near plane this close costs no precision further off.
NEAREST_FRACTION = 1e-9


def light_kinds(scene: Scene) -> tuple[int, ...]:
    """Each light's kind, as LIGHT_KINDS numbers them."""
    return tuple(LIGHT_KINDS["LIGHT_DIRECTIONAL"] if light.position is None
                 else LIGHT_KINDS["LIGHT_SPOT"] if light.spot_direction is not None
                 else LIGHT_KINDS["LIGHT_POINT"] if light.attenuation == (1.0, 0.0, 0.0)
                 else LIGHT_KINDS["LIGHT_POINT_ATTENUATED"] for light in scene.lights)


def scene_model(scene: Scene, options: RenderOptions) -> Model:
    """The illumination model's choices for this scene, as the pipelines compile them."""
    return Model(light_kinds(scene), options.specular, options.power, options.viewer,
                 options.normalise == "clamp", options.model, options.fresnel,
                 options.radiosity,
                 any(material.translucency > 0.0 for material in scene_surfaces(scene)),
                 texture_kinds(scene), texture_floats(scene) <= layout.TEXTURE_HEAD_FLOATS,
                 scene.atmosphere is not None and bool(scene.atmosphere.effects))


def scene_surfaces(scene: Scene) -> list[Material]:
    """Every surface the scene's objects may show: their materials and their textures' surfaces."""
    return [surface for obj in scene.objects for surface in texture_surfaces(obj.material)]


def depth_span_offset(camera: Camera, near: float, far: float) -> float:
    """What the trace mode's rays add to each point's own offset (trace.wgsl's offset_at): an
    orthographic camera's share of its depth span, over which its depth is linear; none in
    perspective, whose depth's rounding is relative to the distance."""
    return RAY_OFFSET_SHARE * (far - near) if camera.orthographic else 0.0


def depth_range(camera: Camera, draws: list[Draw]) -> tuple[float, float]:
    """The (near, far) planes' distances along the view axis for this view.

    Perspective (far is infinite): near is half the depth of the nearest object's bounds
    where every object lies wholly in front of the eye, else (an object reaches the eye's
    plane, or holds the eye) a sliver of the farthest depth. Orthographic: the bounds' nearest
    and farthest depths with a little room, behind the eye too. Nothing in view is cut away.
    """
    if not draws:
        return 1.0, 2.0 if camera.orthographic else math.inf
    _, _, forward = camera.basis()
    eye = np.asarray(camera.eye)
    # A box's depths run, axis by axis, between its low and high ends along `forward`.
    low = np.array([draw.low for draw in draws]) * forward
    high = np.array([draw.high for draw in draws]) * forward
    eye_depth = float(eye @ forward)
    nearest = float(np.minimum(low, high).sum(axis=1).min()) - eye_depth
    farthest = float(np.maximum(low, high).sum(axis=1).max()) - eye_depth
    if camera.orthographic:
        size = float(np.linalg.norm(np.max([d.high for d in draws], axis=0)
                                    - np.min([d.low for d in draws], axis=0)))
        room = 1e-3 * max(farthest - nearest, size, 1e-30)
        return nearest - room, farthest + room
    if farthest <= 0.0:
        return 1.0, math.inf  # everything behind the eye: nothing to draw
    if nearest > 0.0:
        return 0.5 * nearest, math.inf
    return farthest * NEAREST_FRACTION, math.inf


def drawn_rectangle(camera: Camera, draws: list[Draw], near: float, far: float,
                    window: tuple[int, int, int, int]) -> tuple[int, int, int, int]:
    """The pixels (x0, y0, x1, y1, ends excluded) of the `window` tile that what is drawn
    can cover: round the projections of the corners of every object's bounds, a pixel of room
    each side; the whole tile where a corner is not in front of the eye (its projection is no
    bound there)."""
    width, height = window[2], window[3]
    if not draws:
        return 0, 0, 0, 0
    low = np.array([draw.low for draw in draws], np.float64)
    high = np.array([draw.high for draw in draws], np.float64)
    picks = np.array([[(k >> axis) & 1 for axis in range(3)] for k in range(8)], bool)
    corners = np.where(picks[None], high[:, None], low[:, None]).reshape(-1, 3)
    clip = np.concatenate([corners, np.ones((len(corners), 1))], axis=1) \
        @ camera.view_projection(near, window, far).T
    if not camera.orthographic and not bool(np.all(clip[:, 3] > 1e-9 * np.abs(clip[:, :3]).max(
            initial=1.0))):
        return 0, 0, width, height
    ndc = clip[:, :2] / clip[:, 3:4]
    x = (ndc[:, 0] + 1.0) * 0.5 * width
    y = (1.0 - ndc[:, 1]) * 0.5 * height
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return 0, 0, width, height
    x0, x1 = np.clip([math.floor(x.min()) - 1, math.ceil(x.max()) + 2], 0, width)
    y0, y1 = np.clip([math.floor(y.min()) - 1, math.ceil(y.max()) + 2], 0, height)
    return int(x0), int(y0), int(x1), int(y1)


def relative_camera(camera: Camera, origin: np.ndarray) -> Camera:
    """The camera with its points relative to `origin`, as the device sees the scene: its
    coordinates are 32-bit, so they are kept small near the geometry (worked out in float64).
    (A copy with two points moved, not a new Camera: the camera was checked when made.)"""
    moved = copy.copy(camera)
    moved.eye = tuple(np.subtract(camera.eye, origin).tolist())
    moved.look = tuple(np.subtract(camera.look, origin).tolist())
    return moved


def light_rows(scene: Scene, origin: np.ndarray) -> np.ndarray:
    """The lights uniform: each light's row, positions relative to the scene's `origin`."""
    if len(scene.lights) > MAX_LIGHTS:
        raise InputError(f"{len(scene.lights)} lights: at most {MAX_LIGHTS} in one scene")
    lights = np.zeros(light_capacity(len(scene.lights)), layout.dtype(layout.LIGHT))
    view_direction = -scene.camera.basis()[2]   # V of a viewer at infinity
    for row, light, kind in zip(lights, scene.lights, light_kinds(scene)):
        if light.position is not None:
            row["position"] = (*np.subtract(light.position, origin), kind)
        else:
            assert light.direction is not None
            row["position"] = (*light.direction, kind)
            # the notes' "keep H constant": L and V are the same at every point
            halfway = np.add(light.direction, view_direction)
            row["halfway"] = (*(halfway / max(np.linalg.norm(halfway), 1e-30)), 0.0)
        row["colour"] = (*light.colour, 0.0)
        row["attenuation"] = (*light.attenuation, light.radius)
        # no cone: cosines -2 and -1, below any angle's, so the fade is always 1
        outer_cos, inner_cos = -2.0, -1.0
        if light.spot_direction is not None:
            row["spot"] = (*light.spot_direction, light.spot_power)
            if light.spot_cone is not None:
                inner, outer = np.radians(light.spot_cone)
                outer_cos, inner_cos = np.cos(outer), np.cos(inner)
        row["cone"] = (outer_cos, inner_cos, float(light.shadows), 0.0)
    return lights


def material_rows(scene: Scene, geometry: SceneGeometry) -> np.ndarray:
    """Each object's material row (at least one row)."""
    table = np.zeros(max(len(scene.objects), 1), layout.dtype(layout.MATERIAL))
    starts = texture_starts(scene)
    for index, (row, obj) in enumerate(zip(table, scene.objects)):
        fill_material_row(row, obj.material, index, geometry.draws[index].first_face,
                          starts[index])
    return table


def fill_material_row(row: np.ndarray, material: Material, index: int, first_face: int,
                      textures: int) -> None:
    """One material's row: `index` the object's (the colour pass's object output and the
    table of powers read it), `first_face` its first face (by which surface_faces.wgsl tells
    objects apart), `textures` where its solid textures begin in solid_textures (0: none)."""
    row["ambient"] = (*material.ambient, float(index))
    row["diffuse"] = (*material.diffuse, float(first_face))
    row["specular"] = (*material.specular, material.specpow)
    row["surface"] = (float(material.shadowed), material.reflect, material.transp,
                      material.index)
    row["body"] = (*material.body, material.extinct)
    n, k = material.complex_index()
    row["physical"] = (*n, material.roughness)
    row["extinction"] = (*k, float(material.conductor is not None))
    diffuse_through, highlight_through = material.translucent_light
    row["translucent"] = (*diffuse_through, material.stexp)
    row["transmitted"] = (*highlight_through, float(textures))


def write_scene_data(context: GpuContext, scene: Scene, geometry: SceneGeometry,
                     power: str) -> None:
    """The lights, the materials (a slot an object, and deferred lighting's table) and, with
    `power table`, the tabulated powers, written where they changed."""
    lights = light_rows(scene, geometry.origin)
    if lights.nbytes > context.lights.size:
        context.lights = context.uniform(lights.nbytes)
    context.write_uniform(context.lights, lights)
    table = material_rows(scene, geometry)
    slots = np.zeros((len(table), MATERIAL_STRIDE), np.uint8)
    slots[:, :table.itemsize] = table.view(np.uint8).reshape(len(table), table.itemsize)
    if slots.nbytes > context.materials.size:
        context.materials = context.uniform(slots.nbytes)
    context.write_uniform(context.materials, slots)
    if len(table) <= MAX_DEFERRED_OBJECTS:
        context.write_uniform(context.material_table, table)
    textures = texture_data(scene, geometry)
    if textures.tobytes() != context.texture_bytes:
        context.solid_textures = context.upload(textures, context.wgpu.BufferUsage.STORAGE)
        head = np.zeros(layout.TEXTURE_HEAD_FLOATS, np.float32)
        head[:min(len(textures), len(head))] = textures[:len(head)]
        context.write_uniform(context.texture_head, head)
        context.texture_bytes = textures.tobytes()
    powers = tuple(obj.material.specpow for obj in scene.objects)
    if power == "table" and powers != context.table_powers:
        context.power_table = context.upload(power_table(powers),
                                             context.wgpu.BufferUsage.STORAGE)
        context.table_powers = powers


class FrameUniforms:
    """The frame uniform of each tile: the last one again where the camera, the window, the
    geometry and the settings it holds are the same (a frame that moves only a light)."""

    def __init__(self) -> None:
        self._last: KeptByIdentity[np.ndarray] = KeptByIdentity()

    def get(self, scene: Scene, options: RenderOptions, geometry: SceneGeometry,
            window: tuple[int, int, int, int]) -> np.ndarray:
        camera = scene.camera
        # (vectors copied as tuples of numbers: a list or array changed in place is new)
        key = (tuple(camera.eye), tuple(camera.look), tuple(camera.up), camera.fov, camera.vfov,
               camera.width, camera.height, camera.projection, camera.view_height,
               None if camera.principal is None else tuple(camera.principal), window,
               tuple(scene.ambient), tuple(scene.background), len(scene.lights),
               tuple(options.wire_colour), options.line_width, tuple(options.cutoff),
               options.maxdepth, camera.aperture, camera.focaldist, camera.lens,
               scene.atmosphere)
        return self._last.get((geometry,), key,
                              lambda: frame_uniform(scene, options, geometry, window))


def frame_uniform(scene: Scene, options: RenderOptions, geometry: SceneGeometry,
                  window: tuple[int, int, int, int]) -> np.ndarray:
    near, far = depth_range(scene.camera, geometry.draws)
    camera = relative_camera(scene.camera, geometry.origin)
    frame = np.zeros((), layout.dtype(layout.FRAME))
    frame["view_proj"] = camera.view_projection(near, window, far).T
    # From the whole image's pixels, not the tile's, so that a pixel's point depends on
    # the tiling only through its depth.
    pixels_to_ndc = np.array([[2.0 / camera.width, 0.0, 0.0, -1.0],
                              [0.0, -2.0 / camera.height, 0.0, 1.0],
                              [0.0, 0.0, 1.0, 0.0],
                              [0.0, 0.0, 0.0, 1.0]])
    frame["pixel_to_world"] = (np.linalg.inv(camera.view_projection(near, far=far))
                               @ pixels_to_ndc).T
    frame["eye"] = (*camera.eye, 1.0)
    frame["view_direction"] = (*-camera.basis()[2], 0.0)
    frame["ambient"] = (*scene.ambient, 0.0)
    frame["wire"] = (*options.wire_colour, options.line_width)
    frame["viewport"] = (window[2], window[3], window[0], window[1])
    frame["light_limit"] = 1.0 / max(len(scene.lights), 1)
    frame["ray_offset"] = depth_span_offset(camera, near, far)
    frame["orthographic"] = float(camera.orthographic)
    frame["ray_tree"] = (*options.cutoff, options.maxdepth)
    frame["background"] = (*scene.background, 1.0)
    frame["drawn"] = drawn_rectangle(scene.camera, geometry.draws, near, far, window)
    frame["lens"] = lens_row(scene.camera)
    frame["sample_point"] = (*scene.camera.lens, 0.0, 0.0)
    atmosphere = scene.atmosphere or Atmosphere()
    frame["atmosphere"] = (len(atmosphere.effects), atmosphere.index, 0.0, 0.0)
    frame["effects"] = atmosphere.packed().reshape(-1, 4)
    frame["world_origin"] = (*geometry.origin, 0.0)
    return frame


def lens_row(camera: Camera) -> tuple[float, float, float, float]:
    """Rayshade's depth of field (viewing.c, focus_blur_ray): the sample's point of the lens
    square, `aperture` each way along the picture's right and up, less the eye, and the focal
    distance (the look point's where none is given); zeros for a pinhole (and for an
    orthographic camera, whose rays Rayshade does not have)."""
    if camera.aperture <= 0.0 or camera.orthographic:
        return (0.0, 0.0, 0.0, 0.0)
    right, up, _ = camera.basis()
    offset = camera.aperture * (camera.lens[0] * right + camera.lens[1] * up)
    focal = camera.focaldist or float(np.linalg.norm(np.subtract(camera.look, camera.eye)))
    return (*offset.tolist(), focal)


def output_uniform(scene: Scene, options: RenderOptions, width: int, height: int) -> Any:
    output = np.zeros((), layout.dtype(layout.OUTPUT))
    output["background"] = (*scene.background, 1.0)
    output["width"] = width
    output["height"] = height
    output["inverse_gamma"] = 1.0 / options.gamma
    return output
