"""The Renderer: owns the device, the uploaded scene, the pipelines and the frame targets."""

from __future__ import annotations

import copy
import math
import threading
import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from wgshade.geometry.mesh import (
    WireEdges,
    closed_winding,
    face_polygons,
    flat_shading_colours,
    flat_shading_vertices,
    vertex_normals,
    wire_edges,
)
from wgshade.gpu import layout
from wgshade.gpu.device import Device, DeviceError, get_device
from wgshade.gpu.layout import (
    COLOUR_FORMAT,
    DEPTH_FORMAT,
    IDS_FORMAT,
    LIGHT_KINDS,
    MATERIAL_STRIDE,
    MAX_DEFERRED_OBJECTS,
    MAX_LIGHTS,
    NORMAL_FORMAT,
    PICKED_MATERIALS,
    PICTURE_FORMAT,
    SURFACE_FACE_LIMIT,
    SURFACE_FORMAT,
    normalise_mode_id,
)
from wgshade.gpu.pipelines import (
    COVERED_RUNS,
    OUTPUT_WORKGROUP_SIZE,
    PipelineCache,
    PipelineKey,
    Rays,
    output_workgroups,
)
from wgshade.gpu.readback import ReadbackPool
from wgshade.gpu.shaders import Model, light_capacity
from wgshade.gpu.techniques import WIREFRAME, Technique, technique
from wgshade.model.illumination import power_table
from wgshade.output import attributes as attribute_outputs
from wgshade.radiosity.solver import Solution, radiosity_scene, solve
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError, SceneWarning, check_size
from wgshade.scene.objects import Csg, Mesh, Object, Scene
from wgshade.scene.options import RenderOptions
from wgshade.trace import bvh

LARGEST_TILE_SIDE = 4096
# Output bind groups kept for each tile size and kind of source, one for each pixel buffer.
SOURCES_KEPT = 4
# Renderer.cast_rays: rays a workgroup (wgsl/ray_queries.wgsl), and the most at once
QUERY_WORKGROUP = 64
MAX_QUERY_RAYS = 1 << 24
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
                 any(obj.material.translucency > 0.0 for obj in scene.objects))


def _warn_of_radiosity(scene: Scene, options: RenderOptions) -> None:
    """What radiosity draws, or its absence leaves undrawn, said rather than passed over."""
    if not options.radiosity and any(max(obj.material.emit) > 0.0 for obj in scene.objects):
        warnings.warn("'emit' is drawn with radiosity only (--radiosity): without it emitters "
                      "are lit as any surface", SceneWarning, stacklevel=4)
    if options.radiosity and any(obj.material.texture is not None or obj.mesh.colours is not None
                                 for obj in scene.objects):
        warnings.warn("radiosity takes each surface's one diffuse colour: its textures and "
                      "vertex colours are not drawn with it", SceneWarning, stacklevel=4)
    if options.radiosity and scene.solids:
        warnings.warn("radiosity meshes each CSG solid as the union of its objects (the trace "
                      "mode's rays see the solid itself)", SceneWarning, stacklevel=4)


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


def texture_coordinates(meshes: Sequence[Mesh], corners: Sequence[np.ndarray | None]
                        ) -> np.ndarray:
    """The meshes' texture coordinates for the device, each mesh's vertices followed by those
    of `corners` (flat mode's provoking vertices; None: none), v turned so that 0 is the
    image's top row; zeros for meshes without, a stand-in where none has any."""
    if not any(mesh.uvs is not None for mesh in meshes):
        return np.zeros(4, np.float32)
    rows = []
    for mesh, extra in zip(meshes, corners):
        uvs = mesh.uvs if mesh.uvs is not None else np.zeros((len(mesh.vertices), 2))
        rows += [uvs] + ([] if extra is None else [uvs[extra]])
    uvs = np.concatenate(rows)
    return np.column_stack([uvs[:, 0], 1.0 - uvs[:, 1]]).astype(np.float32)


def scene_textured(scene: Scene) -> bool:
    """Whether an object of the scene has a texture and the coordinates to draw it."""
    return any(obj.material.texture is not None and obj.mesh.uvs is not None
               for obj in scene.objects)


def drawn_textures(scene: Scene, drawing: Technique) -> list[np.ndarray | None]:
    """Each object's texture as this technique draws it: textures are drawn with perspective-
    correct interpolation (screen-space and scan-line Gouraud and Phong, and the wire frame,
    draw the material's colours), on meshes with texture coordinates."""
    textures = [obj.material.texture if obj.mesh.uvs is not None else None
                for obj in scene.objects]
    if any(obj.material.texture is not None and obj.mesh.uvs is None for obj in scene.objects):
        warnings.warn("a textured material is on a mesh without texture coordinates (uvs): it "
                      "is drawn in its colours alone", SceneWarning, stacklevel=5)
    if drawing.vertices in ("pulled", "edges"):
        if drawing.vertices == "pulled" and any(t is not None for t in textures):
            warnings.warn("textures are drawn with perspective interpolation only: with screen "
                          "or scanline interpolation the textured objects show their "
                          "materials' colours", SceneWarning, stacklevel=5)
        return [None] * len(textures)
    return textures


# The trace mode's rays start this far off a surface, as a fraction of the scene's size: far
# enough past the 32-bit rounding of a point rebuilt from depth (about 1e-7 of its distance)
# that a surface does not shadow itself, near enough that a shadow cast by a touching object
# starts where it touches.
RAY_OFFSET = 1e-4


def ray_offset(geometry: SceneGeometry) -> float:
    if not geometry.draws:
        return 0.0
    low = np.min([draw.low for draw in geometry.draws], axis=0)
    high = np.max([draw.high for draw in geometry.draws], axis=0)
    return RAY_OFFSET * float(np.linalg.norm(high - low))


# The trace mode lights its lights in at most this many groups, a pass each, where one pass
# runs past llvmpipe's loop limit (trace.wgsl); each try multiplies the count of groups by
# LIGHT_GROUP_GROWTH. Each group's entry in the table of groups starts at a multiple of
# the alignment that uniform bindings' offsets keep to.
MAX_LIGHT_GROUPS = 64
LIGHT_GROUP_GROWTH = 4
UNIFORM_OFFSET_ALIGNMENT = 256
# trace.wgsl's LightGroup.step
ALL_LIGHTS, FIRST_GROUP, MIDDLE_GROUP, LAST_GROUP = range(4)


def light_group_ranges(light_count: int, groups: int) -> list[tuple[int, int]]:
    """(first, end) of each group when `light_count` lights are lit in about `groups`
    groups of equal size: one group, perhaps empty, for one."""
    size = max(math.ceil(light_count / max(groups, 1)), 1)
    return [(first, min(first + size, light_count))
            for first in range(0, max(light_count, 1), size)]


def light_group_table(ranges: list[tuple[int, int]]) -> np.ndarray:
    """trace.wgsl's LightGroup for each group, one at each aligned offset."""
    words = UNIFORM_OFFSET_ALIGNMENT // 4
    table = np.zeros((len(ranges), words), np.uint32)
    for index, (first, end) in enumerate(ranges):
        step = (ALL_LIGHTS if len(ranges) == 1 else FIRST_GROUP if index == 0
                else LAST_GROUP if index == len(ranges) - 1 else MIDDLE_GROUP)
        table[index, :4] = (first, end, step, 2)
    return table


# The samples' jitter comes from this seed: the same in every frame, so nothing flickers.
SAMPLE_SEED = 20261216


def sample_offsets(samples: int, jitter: bool) -> list[tuple[float, float]]:
    """Offsets from a pixel's centre (in pixels, -0.5 to 0.5) of samples x samples stratified
    samples: each cell's centre, or a point drawn in it from a fixed seed."""
    cells = (np.arange(samples) + 0.5) / samples - 0.5
    grid = [(float(x), float(y)) for y in cells for x in cells]
    if not jitter:
        return grid
    spread = np.random.default_rng(SAMPLE_SEED).uniform(-0.5, 0.5, (len(grid), 2)) / samples
    return [(x + float(a), y + float(b)) for (x, y), (a, b) in zip(grid, spread)]


def faces_in_surface(geometry: SceneGeometry) -> bool:
    """Whether deferred Phong can carry each pixel's face in its surface target
    (surface_faces.wgsl): few enough objects and faces."""
    return len(geometry.draws) <= PICKED_MATERIALS and sum(
        draw.face_count for draw in geometry.draws) < SURFACE_FACE_LIMIT


def relative_positions(meshes: Sequence[Mesh], origin: np.ndarray) -> np.ndarray:
    """The meshes' vertices, one after another, relative to `origin`, as the device keeps
    them (float32, small near the geometry)."""
    return (np.concatenate([mesh.vertices for mesh in meshes]) - origin).astype(np.float32)


def relative_camera(camera: Camera, origin: np.ndarray) -> Camera:
    """The camera with its points relative to `origin`, as the device sees the scene: its
    coordinates are 32-bit, so they are kept small near the geometry (worked out in float64).
    (A copy with two points moved, not a new Camera: the camera was checked when made.)"""
    moved = copy.copy(camera)
    moved.eye = tuple(np.subtract(camera.eye, origin).tolist())
    moved.look = tuple(np.subtract(camera.look, origin).tolist())
    return moved


@dataclass
class Draw:
    first_face: int
    face_count: int
    object_index: int
    closed: bool          # back faces may be culled, while the eye is outside
    low: np.ndarray       # the object's bounds
    high: np.ndarray

    def culled_from(self, camera: Camera) -> bool:
        """Whether back faces are culled seen from `camera`: a closed mesh seen from outside.
        From inside (or on) its bounds the inner walls face the eye and are drawn lit; an
        orthographic camera's viewer is at infinity, outside."""
        eye = np.asarray(camera.eye)
        return self.closed and (camera.orthographic or not bool(
            np.all((self.low <= eye) & (eye <= self.high))))


def side_of_winding(mesh: Mesh) -> np.ndarray:
    """1 for each face whose winding's normal points the way its corners' normals do, else
    -1."""
    corners = mesh.vertices[mesh.faces]
    winding = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    along = np.sum(winding * vertex_normals(mesh)[mesh.faces].sum(axis=1), axis=-1)
    return np.where(along >= 0.0, 1.0, -1.0).astype(np.float32)


@dataclass
class RayHits:
    """Renderer.cast_rays' answer for each ray: the distance to its nearest hit (inf where it
    meets nothing before its reach; NaN where only whether it meets anything was asked), the
    object's index in scene.objects and the face's within its mesh (-1 where none), and
    whether it meets anything."""

    distance: np.ndarray
    object: np.ndarray
    face: np.ndarray
    hit: np.ndarray


@dataclass
class SceneGeometry:
    """One scene's meshes, concatenated and uploaded once, relative to `origin`: the point of
    their bounds nearest to the world's origin. The device's coordinates are 32-bit, so a
    scene far from 0 keeps its detail (to its own size x 2^-24), and a scene round 0 is
    uploaded as it is."""

    meshes: tuple[Mesh, ...]
    origin: np.ndarray
    positions: Any
    indices: Any
    draws: list[Draw]
    colours: Any          # each vertex's colour (a 16-byte stand-in where none has one)
    coloured: bool        # some mesh has vertex colours
    uvs: Any              # each vertex's texture coordinates, v turned to WebGPU's (or stand-in)
    normals: Any = None
    # normals and face polygons, for screen-space (False) and scan-line (True) interpolation
    polygon_groups: dict[bool, Any] = field(default_factory=dict)
    # flat mode's positions, face data, indices, colours and texture coordinates
    flat: tuple[Any, Any, Any, Any, Any] | None = None
    # deferred Phong's, with object and face outputs: the normals and faces of flat mode's
    # vertices (each face's first corner copied, its provoking vertex)
    provoking: tuple[Any, Any] | None = None
    # the trace mode's solids and bind group of its hierarchies (built on first use)
    trace_group: tuple[tuple[Csg, ...], Any] | None = None
    # by the count of lights: the groups of lights the trace mode lights a pass each, where
    # one pass with all of them ran past llvmpipe's loop limit (trace.wgsl)
    light_groups: dict[int, int] = field(default_factory=dict)
    loop_limit_warned: bool = False
    # the wire frame's: each mesh's edges, the bands' buffer and the bind group
    wire: tuple[list[WireEdges], Any, Any] | None = None
    # its faces' corners, each a vertex of its own: positions, and corner and drawn edges
    wire_corners: tuple[Any, Any] | None = None
    # the viewer the bands in the wire frame's buffer were chosen for, and where each draw's
    # bands start there: a frame from the same viewer reuses them
    wire_bands: tuple[tuple[float, ...], list[int]] | None = None


@dataclass
class FrameSource:
    """The render pass's target and the output pass's bind group that reads it, made for the
    frame's pixel buffer and record of ids (`bound`)."""

    view: Any
    output_group: Any
    bound: tuple[Any, Any]


@dataclass
class FrameTargets:
    """Render targets and readback buffers for one tile size."""

    width: int
    height: int
    depth_view: Any
    # the buffer the output pass writes pixels into, and the one they are read back from
    # (the same where storage maps): `readback` taken from `pixel_pool` for each tile
    pixels: Any
    pixel_pool: ReadbackPool
    readback: Any = None
    # by whether the frame is lit deferred and whether its surface carries faces (_source):
    # the colour target or the surface target (made on first use), bound with the pixel
    # buffers of the last SOURCES_KEPT tiles, the newest first (a caller that keeps its last
    # picture while the next is drawn has the next drawn into another buffer)
    sources: dict[tuple[bool, bool], list[FrameSource]] = field(default_factory=dict)
    depth_texture: Any = None
    # the attribute pass's targets and their readback buffers, by name (made on first use)
    attribute_views: dict[str, Any] = field(default_factory=dict)
    attribute_readback: dict[str, Any] = field(default_factory=dict)
    # deferred lighting's record of objects, faces and depths (surface_faces.wgsl) and the
    # buffer it is read back from (the same where storage maps), taken for each tile that
    # records, from `recorded_pool` (made on first use)
    recorded: tuple[Any, Any] | None = None
    recorded_pool: ReadbackPool | None = None
    recorded_storage: Any = None   # the record where storage cannot be mapped
    # deferred lighting's list of the covered runs of rows, and its indirect dispatch
    # (covered_runs.wgsl), made on first use
    covered_runs: tuple[Any, Any] | None = None
    # the colours deferred lighting leaves to find a frame's peak in (made on first use)
    lit_colours: Any = None
    # whether the last tile encoded left its objects, faces and depth in `recorded`, rather
    # than in targets copied out
    recorded_ids: bool = False
    # the picture's own target (PICTURE_FORMAT), its view, the pool of buffers it is copied
    # into and their bytes a row (made on first use); whether `readback` is one of them
    picture: tuple[Any, Any, ReadbackPool, int] | None = None
    readback_is_picture: bool = False
    # the trace mode's sums of its groups of lights (trace.wgsl's light_sums), and the traced
    # pass's group 3 by the index of its group of lights and whether there are several
    light_sums: Any = None
    light_group_bindings: dict[tuple[int, bool], Any] = field(default_factory=dict)


@dataclass
class Renderer:
    """Renders Scenes on one device; the geometry of a scene is uploaded once.

    A second frame of the same scene with moved lights, eye or materials rewrites only the
    small uniform buffers. Geometry is keyed by the Mesh objects themselves:
    give a changed mesh as a new Mesh.
    """

    device: Device = field(default_factory=get_device)
    tile_side: int = LARGEST_TILE_SIDE

    def __post_init__(self) -> None:
        with self.device.lock:
            self._create_resources()

    def _create_resources(self) -> None:
        import wgpu

        self._wgpu = wgpu
        self.pipelines = PipelineCache(self.device.device)
        self._geometry: dict[tuple[int, ...], SceneGeometry] = {}
        self._targets: dict[tuple[int, int], FrameTargets] = {}
        usage = wgpu.BufferUsage
        gpu = self.device.device
        self._frame_buffer = gpu.create_buffer(size=layout.dtype(layout.FRAME).itemsize,
                                               usage=usage.UNIFORM | usage.COPY_DST)
        self._output_buffer = gpu.create_buffer(size=layout.dtype(layout.OUTPUT).itemsize,
                                                usage=usage.UNIFORM | usage.COPY_DST)
        self._peak = gpu.create_buffer(size=16,
                                       usage=usage.STORAGE | usage.COPY_DST | usage.COPY_SRC)
        self._peak_readback = gpu.create_buffer(size=16,
                                                usage=usage.MAP_READ | usage.COPY_DST)
        # The traced pass's count of pixels whose loops llvmpipe cut short, and each group of
        # lights' first and end light, step and the constant 2 (trace.wgsl's LightGroup), one
        # at each offset at which a uniform binding may start.
        self._loop_limit_hits = gpu.create_buffer(
            size=16, usage=usage.STORAGE | usage.COPY_DST | usage.COPY_SRC)
        self._light_group_table = self._uniform(MAX_LIGHT_GROUPS * UNIFORM_OFFSET_ALIGNMENT)
        self._no_light_sums = gpu.create_buffer(size=16, usage=usage.STORAGE)
        self._lights = self._uniform(layout.dtype(layout.LIGHT).itemsize)
        self._materials = self._uniform(MATERIAL_STRIDE)   # one slot an object, for dynamic offsets
        # Deferred lighting's materials: a uniform array as large as a binding holds.
        self._material_table = self._uniform(MAX_DEFERRED_OBJECTS
                                             * layout.dtype(layout.MATERIAL).itemsize)
        # cos^n tabulated per object for `power table`, and the powers it was made for
        self._power_table = self._upload(np.zeros(4, np.float32), usage.STORAGE)
        self._table_powers: tuple[float, ...] = ()
        # the last frame uniform made, its key and geometry (_frame_uniform)
        self._last_frame_uniform: tuple[tuple[Any, ...], SceneGeometry, np.ndarray] | None = None
        self._solutions: dict[tuple[Any, ...], tuple[list[Object], Solution]] = {}
        # the last solution's objects as drawn, by the materials drawn with it
        self._radiosity_objects: dict[tuple[Any, ...], tuple[Any, list[Object]]] = {}
        self._bind_groups: dict[tuple[int, ...], Any] = {}
        # the bytes last written into each uniform buffer (_write_uniform), with the buffer
        self._uniform_bytes: dict[int, tuple[Any, bytes]] = {}
        self._lighting_groups: dict[tuple[int, ...], Any] = {}
        # Textures by the id of their texels, with the texels: those of the last scene drawn.
        self._textures: dict[int | None, tuple[np.ndarray | None, Any]] = {}
        # glTF's defaults: linear filtering, repeating beyond 0..1.
        self._empty_group = gpu.create_bind_group(layout=self.pipelines.empty_layout,
                                                  entries=[])
        self._sampler = gpu.create_sampler(address_mode_u="repeat", address_mode_v="repeat",
                                           mag_filter="linear", min_filter="linear")
        self._edge_sampler = gpu.create_sampler()   # (clamped to the edges, nearest)

    # ----- buffers

    def _write_uniform(self, buffer: Any, data: np.ndarray) -> None:
        """`data` into the uniform `buffer`, unless it holds those very bytes already (a
        frame that moves only a light rewrites only the lights)."""
        raw = data.tobytes()
        last = self._uniform_bytes.get(id(buffer))
        if last is not None and last[0] is buffer and last[1] == raw:
            return
        self._uniform_bytes[id(buffer)] = (buffer, raw)
        self.device.queue.write_buffer(buffer, 0, raw)

    def _uniform(self, size: int) -> Any:
        usage = self._wgpu.BufferUsage
        return self.device.device.create_buffer(size=size, usage=usage.UNIFORM | usage.COPY_DST)

    def _upload(self, data: np.ndarray, usage: int) -> Any:
        data = np.ascontiguousarray(data)
        buffer = self.device.device.create_buffer(size=max(data.nbytes, 16),
                                                  usage=usage | self._wgpu.BufferUsage.COPY_DST)
        if data.nbytes:
            self.device.queue.write_buffer(buffer, 0, data)
        return buffer

    def geometry(self, scene: Scene) -> SceneGeometry:
        meshes = tuple(obj.mesh for obj in scene.objects)
        key = tuple(id(mesh) for mesh in meshes) + tuple(
            -1 if obj.cull is None else int(obj.cull) for obj in scene.objects)
        cached = self._geometry.get(key)
        if cached is not None and all(a is b for a, b in zip(cached.meshes, meshes)):
            return cached
        usage = self._wgpu.BufferUsage
        draws, faces, offset_vertices, offset_faces = [], [], 0, 0
        for index, obj in enumerate(scene.objects):
            closed = obj.cull
            if closed is None:
                winding = closed_winding(obj.mesh.faces, obj.mesh.vertices, obj.mesh.point_ids)
                closed = winding > 0
                if winding < 0:
                    warnings.warn(f"{obj.mesh.name or 'mesh'} is closed but wound inside out "
                                  "(its normals point inwards): drawn two-sided, without "
                                  "culling; reverse its faces' winding to fix it",
                                  SceneWarning, stacklevel=4)
            draws.append(Draw(offset_faces, len(obj.mesh.faces), index, closed,
                              obj.mesh.vertices.min(axis=0).astype(np.float64),
                              obj.mesh.vertices.max(axis=0).astype(np.float64)))
            faces.append(obj.mesh.faces.astype(np.uint32) + np.uint32(offset_vertices))
            offset_vertices += len(obj.mesh.vertices)
            offset_faces += len(obj.mesh.faces)
        origin = np.zeros(3)
        if meshes:
            origin = np.clip(0.0, np.min([draw.low for draw in draws], axis=0),
                             np.max([draw.high for draw in draws], axis=0))
            positions = relative_positions(meshes, origin)
            index_data = np.concatenate(faces)
        else:
            positions = np.zeros((1, 3), np.float32)
            index_data = np.zeros((1, 3), np.uint32)
        coloured = any(mesh.colours is not None or mesh.face_colours is not None
                       for mesh in meshes)
        colours = np.concatenate([mesh.colours if mesh.colours is not None
                                  else np.ones((len(mesh.vertices), 3)) for mesh in meshes]
                                 ).astype(np.float32) if coloured else np.zeros(4, np.float32)
        geometry = SceneGeometry(
            meshes=meshes,
            origin=origin,
            positions=self._upload(positions, usage.VERTEX | usage.STORAGE),
            indices=self._upload(index_data, usage.INDEX | usage.STORAGE),
            draws=draws,
            colours=self._upload(colours, usage.STORAGE),
            coloured=coloured,
            uvs=self._upload(texture_coordinates(meshes, [None] * len(meshes)), usage.STORAGE),
        )
        self._geometry = {key: geometry}  # the scene being animated is the one worth keeping
        self._bind_groups = {}
        return geometry

    def _normals(self, geometry: SceneGeometry) -> Any:
        if geometry.normals is None:
            normals = np.concatenate([vertex_normals(mesh) for mesh in geometry.meshes]) \
                if geometry.meshes else np.zeros((1, 3), np.float32)
            usage = self._wgpu.BufferUsage
            geometry.normals = self._upload(normals.astype(np.float32),
                                            usage.VERTEX | usage.STORAGE)
        return geometry.normals

    def _flat_buffers(self, geometry: SceneGeometry) -> tuple[Any, Any, Any, Any]:
        if geometry.flat is None:
            usage = self._wgpu.BufferUsage
            positions, data, faces = [], [], []
            count = 0
            for mesh in geometry.meshes:
                mesh_positions, mesh_data, mesh_faces = flat_shading_vertices(mesh,
                                                                              geometry.origin)
                positions.append(mesh_positions)
                data.append(mesh_data)
                faces.append(mesh_faces + np.uint32(count))
                count += len(mesh_positions)
            if not geometry.meshes:
                positions, data, faces = [np.zeros((1, 3), np.float32)], \
                    [np.zeros((1, 6), np.float32)], [np.zeros((1, 3), np.uint32)]
            colours = geometry.colours
            if geometry.coloured:
                colours = self._upload(np.concatenate([flat_shading_colours(mesh)
                                                       for mesh in geometry.meshes]),
                                       usage.STORAGE)
            # The provoking vertices copy their face's first corner, its coordinates too.
            uvs = self._upload(texture_coordinates(
                geometry.meshes, [mesh.faces[:, 0] for mesh in geometry.meshes]), usage.STORAGE)
            geometry.flat = (self._upload(np.concatenate(positions), usage.VERTEX),
                             self._upload(np.concatenate(data), usage.VERTEX),
                             self._upload(np.concatenate(faces), usage.INDEX), colours, uvs)
        return geometry.flat

    def _provoking_buffers(self, geometry: SceneGeometry) -> tuple[Any, Any]:
        """Vertex normals and faces for flat mode's vertices (see _flat_buffers): each mesh's
        vertices with their own normals and no face, then each face's provoking copy of its
        first corner, with that corner's normal and the face's index in the scene."""
        if geometry.provoking is None:
            normals, faces, first_face = [], [], 0
            for mesh in geometry.meshes:
                vertex = vertex_normals(mesh)
                normals += [vertex, vertex[mesh.faces[:, 0]]]
                faces += [np.zeros(len(mesh.vertices), np.uint32),
                          np.arange(first_face, first_face + len(mesh.faces), dtype=np.uint32)]
                first_face += len(mesh.faces)
            usage = self._wgpu.BufferUsage.VERTEX
            geometry.provoking = (
                self._upload(np.concatenate(normals or [np.zeros((1, 3))]).astype(np.float32),
                             usage),
                self._upload(np.concatenate(faces or [np.zeros(1, np.uint32)]), usage))
        return geometry.provoking

    def _trace_group(self, geometry: SceneGeometry, solids: list[Csg]) -> Any:
        """Group 2 of the traced output pass: the hierarchies over the scene's triangles, in
        the device's coordinates (relative to the scene's origin): one over the objects
        outside CSG solids, one for each object in one; built once per geometry and solids."""
        key = tuple(solids)
        if geometry.trace_group is None or geometry.trace_group[0] != key:
            corners = [(mesh.vertices[mesh.faces] - geometry.origin).astype(np.float32)
                       for mesh in geometry.meshes]
            objects = [np.full(draw.face_count, draw.object_index) for draw in geometry.draws]
            in_solids = [index for solid in solids for index in solid.objects()]
            # Which side of each triangle of a solid's object is out: its winding's normal
            # against its corners' normals (a ray's way in or out is told by it, not by the
            # interpolated normal, which near a silhouette can face both ways)
            sides = [side_of_winding(mesh) if draw.object_index in in_solids
                     else np.ones(draw.face_count, np.float32)
                     for mesh, draw in zip(geometry.meshes, geometry.draws)]
            forest = bvh.build_forest(np.concatenate(corners) if corners
                                      else np.zeros((0, 3, 3), np.float32),
                                      np.concatenate(objects) if objects
                                      else np.zeros(0, np.int64), in_solids,
                                      np.concatenate(sides) if sides else None)
            tables = [solid.truth_table() for solid in solids]
            first_words = np.cumsum([0] + [len(table) for table in tables[:-1]])
            first_trees = np.cumsum([1] + [len(solid.objects()) for solid in solids[:-1]])
            solid_entries = np.array([[tree, len(solid.objects()), word, 0] for tree, solid, word
                                      in zip(first_trees, solids, first_words)]
                                     or [[0, 0, 0, 0]], np.uint32)
            usage = self._wgpu.BufferUsage.STORAGE
            hierarchy = forest.hierarchy
            buffers = [self._upload(hierarchy.nodes, usage),
                       self._upload(hierarchy.triangles, usage),
                       self._upload(hierarchy.slot_faces, usage), self._normals(geometry),
                       geometry.indices, geometry.colours,
                       self._upload(forest.trees, usage),
                       self._upload(solid_entries, usage),
                       self._upload(np.concatenate(tables) if tables
                                    else np.zeros(1, np.uint32), usage)]
            geometry.trace_group = (key, self.device.device.create_bind_group(
                layout=self.pipelines.trace_layout,
                entries=[{"binding": binding, "resource": {"buffer": buffer}}
                         for binding, buffer in enumerate(buffers)]))
        return geometry.trace_group[1]

    def _vertex_offsets(self, geometry: SceneGeometry) -> np.ndarray:
        return np.cumsum([0] + [len(mesh.vertices) for mesh in geometry.meshes[:-1]])

    def _polygon_group(self, geometry: SceneGeometry, whole_polygons: bool) -> Any:
        """Vertex normals and each face's polygon corners: whole quads for scan-line
        interpolation, the face's own triangle for screen-space interpolation."""
        if whole_polygons not in geometry.polygon_groups:
            polygons = np.concatenate([
                face_polygons(mesh, whole_polygons) + np.uint32(offset)
                for mesh, offset in zip(geometry.meshes, self._vertex_offsets(geometry))])
            buffer = self._upload(polygons, self._wgpu.BufferUsage.STORAGE)
            geometry.polygon_groups[whole_polygons] = self.device.device.create_bind_group(
                layout=self.pipelines.polygon_layout, entries=[
                    {"binding": 0, "resource": {"buffer": self._normals(geometry)}},
                    {"binding": 1, "resource": {"buffer": buffer}},
                ])
        return geometry.polygon_groups[whole_polygons]

    def _wire_group(self, geometry: SceneGeometry, viewer: np.ndarray
                    ) -> tuple[Any, list[int]]:
        """The wire frame's bind group, with the bands of the edges that need one seen from
        `viewer` (Camera.towards_viewer) written into it; and where each draw's bands start
        (one more: the end)."""
        if geometry.wire is None:
            meshes = [wire_edges(mesh) for mesh in geometry.meshes]
            usage = self._wgpu.BufferUsage
            bands = self._upload(np.zeros((sum(len(m.edges) for m in meshes), 2), np.uint32),
                                 usage.STORAGE)
            group = self.device.device.create_bind_group(
                layout=self.pipelines.edge_layout,
                entries=[{"binding": 0, "resource": {"buffer": bands}}])
            geometry.wire = (meshes, bands, group)
            faces = np.concatenate([mesh.faces for mesh in geometry.meshes]).astype(np.int64)
            faces += np.repeat(self._vertex_offsets(geometry),
                               [len(mesh.faces) for mesh in geometry.meshes])[:, None]
            masks = np.concatenate([m.face_masks for m in meshes])
            codes = np.arange(3, dtype=np.uint32)[None, :] | (masks[:, None] << np.uint32(2))
            geometry.wire_corners = (
                self._upload(relative_positions(geometry.meshes, geometry.origin)[faces],
                             usage.VERTEX),
                self._upload(codes, usage.VERTEX))
        meshes, bands, group = geometry.wire
        seen_from = tuple(float(value) for value in viewer)
        if geometry.wire_bands is not None and geometry.wire_bands[0] == seen_from:
            return group, geometry.wire_bands[1]
        banded = [edges.banded(viewer) + np.uint32(offset)
                  for edges, offset in zip(meshes, self._vertex_offsets(geometry))]
        starts = np.cumsum([0] + [len(b) for b in banded]).tolist()
        if starts[-1]:
            self.device.queue.write_buffer(bands, 0, np.concatenate(banded))
        geometry.wire_bands = (seen_from, starts)
        return group, starts

    def _targets_for(self, width: int, height: int) -> FrameTargets:
        targets = self._targets.get((width, height))
        if targets is not None:
            return targets
        wgpu, gpu = self._wgpu, self.device.device
        depth = gpu.create_texture(size=(width, height, 1), format=DEPTH_FORMAT,
                                   usage=wgpu.TextureUsage.RENDER_ATTACHMENT
                                   | wgpu.TextureUsage.TEXTURE_BINDING
                                   | wgpu.TextureUsage.COPY_SRC)
        pixels, pool = self._readback_buffers(width * height * 4)
        targets = FrameTargets(width, height, depth.create_view(), pixels, pool,
                               depth_texture=depth)
        self._targets = {(width, height): targets}
        return targets

    def _attribute_target(self, targets: FrameTargets, name: str) -> tuple[Any, Any, Any]:
        """The attribute pass's texture `name` ("depth": the frame's depth texture, "ids",
        "normal"), its view, and the buffer it is copied into for readback."""
        wgpu, gpu = self._wgpu, self.device.device
        if name not in targets.attribute_readback:
            if name == "depth":
                targets.attribute_views[name] = (targets.depth_texture, targets.depth_view)
            else:
                texture = gpu.create_texture(
                    size=(targets.width, targets.height, 1),
                    format=IDS_FORMAT if name == "ids" else NORMAL_FORMAT,
                    usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC)
                targets.attribute_views[name] = (texture, texture.create_view())
            row = attribute_outputs.bytes_per_row(targets.width, name)
            targets.attribute_readback[name] = gpu.create_buffer(
                size=row * targets.height,
                usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
        return (*targets.attribute_views[name], targets.attribute_readback[name])

    def _readback_buffers(self, size: int) -> tuple[Any, ReadbackPool]:
        """For an output pass that writes `size` bytes to read back: the storage buffer it
        writes (None where storage maps: it writes the readback buffer itself) and the pool of
        readback buffers."""
        usage, gpu = self._wgpu.BufferUsage, self.device.device
        if self.device.mappable_storage:
            return None, ReadbackPool(
                lambda: gpu.create_buffer(size=size, usage=usage.STORAGE | usage.MAP_READ))
        return (gpu.create_buffer(size=size, usage=usage.STORAGE | usage.COPY_SRC),
                ReadbackPool(lambda: gpu.create_buffer(size=size,
                                                       usage=usage.MAP_READ | usage.COPY_DST)))

    def _take_readback(self, targets: FrameTargets, picture: bool) -> None:
        """A pixel buffer for the tile about to be encoded: one the picture's own target is
        copied into (`picture`), or one the output pass writes."""
        targets.readback_is_picture = picture
        if picture:
            targets.readback = self._picture_target(targets)[2].take()
            return
        targets.readback = targets.pixel_pool.take()
        if self.device.mappable_storage:
            targets.pixels = targets.readback

    def _picture_target(self, targets: FrameTargets) -> tuple[Any, Any, ReadbackPool, int]:
        """The tile's picture target, its view, the pool of buffers it is copied into, and
        their bytes a row (a multiple of 256, as copies from textures keep)."""
        if targets.picture is None:
            wgpu, gpu = self._wgpu, self.device.device
            texture = gpu.create_texture(size=(targets.width, targets.height, 1),
                                         format=PICTURE_FORMAT,
                                         usage=wgpu.TextureUsage.RENDER_ATTACHMENT
                                         | wgpu.TextureUsage.COPY_SRC)
            row = -(-targets.width * 4 // 256) * 256
            size = row * targets.height
            pool = ReadbackPool(lambda: gpu.create_buffer(
                size=size, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST))
            targets.picture = (texture, texture.create_view(), pool, row)
        return targets.picture

    def _take_recorded(self, targets: FrameTargets) -> None:
        """The buffers deferred lighting records objects, faces and depths in (12 bytes a
        pixel) for the tile about to be encoded, and reads them back from."""
        if targets.recorded_pool is None:
            targets.recorded_storage, targets.recorded_pool = self._readback_buffers(
                targets.width * targets.height * 12)
        readback = targets.recorded_pool.take()
        storage = targets.recorded_storage
        targets.recorded = (readback if storage is None else storage, readback)

    def _source(self, targets: FrameTargets, deferred: bool, faces: bool = False
                ) -> FrameSource:
        """The output pass's source: the surface target (`deferred`) or the colour target."""
        assert not faces or targets.recorded is not None
        bound = (targets.pixels, targets.recorded[0] if faces else None)
        kept = targets.sources.setdefault((deferred, faces), [])
        for source in kept:
            if all(a is b for a, b in zip(source.bound, bound)):
                return source
        wgpu, gpu = self._wgpu, self.device.device
        if kept:   # the same target, bound with this tile's buffers
            view = kept[0].view
        elif faces:  # the same surface target, recorded from
            view = self._source(targets, True).view
        else:
            view = gpu.create_texture(size=(targets.width, targets.height, 1),
                                      format=SURFACE_FORMAT if deferred else COLOUR_FORMAT,
                                      usage=wgpu.TextureUsage.RENDER_ATTACHMENT
                                      | wgpu.TextureUsage.STORAGE_BINDING).create_view()
        entries = [
            {"binding": 0, "resource": {"buffer": self._output_buffer}},
            {"binding": 1, "resource": view},
            {"binding": 2, "resource": {"buffer": targets.pixels}},
            {"binding": 3, "resource": {"buffer": self._peak, "offset": 0, "size": 4}},
        ]
        if deferred:
            # Lighting rebuilds each pixel's point from its depth. To find the peak it lights
            # into the lit colours, which encode_runs then encodes.
            entries += [{"binding": 4, "resource": targets.depth_view},
                        {"binding": 5, "resource": {"buffer": self._lit_colours(targets)}},
                        {"binding": 7, "resource": {"buffer": self._covered_runs(targets)[0]}},
                        {"binding": 9, "resource": self._edge_sampler}]
        if faces:
            entries.append({"binding": 6, "resource": {"buffer": bound[1]}})
        source = FrameSource(view, gpu.create_bind_group(
            layout=self.pipelines.output_layouts[deferred, faces], entries=entries), bound)
        kept[:] = [source] + kept[:SOURCES_KEPT - 1]
        return source

    def _lit_colours(self, targets: FrameTargets) -> Any:
        """The colours deferred lighting leaves where a frame is lit to find its peak (four
        16-bit floats a pixel, deferred_lighting.wgsl), made on first use."""
        if targets.lit_colours is None:
            targets.lit_colours = self.device.device.create_buffer(
                size=8 * targets.width * targets.height, usage=self._wgpu.BufferUsage.STORAGE)
        return targets.lit_colours

    def _covered_runs(self, targets: FrameTargets) -> tuple[Any, Any]:
        """The list of covered runs (a count, the dispatch over them, then the runs) and the
        buffer that dispatch is copied into, for deferred lighting of the targets' tiles."""
        if targets.covered_runs is None:
            usage, gpu = self._wgpu.BufferUsage, self.device.device
            runs = -(-targets.width // OUTPUT_WORKGROUP_SIZE) * targets.height
            targets.covered_runs = (
                gpu.create_buffer(size=16 + 4 * runs,
                                  usage=usage.STORAGE | usage.COPY_SRC | usage.COPY_DST),
                gpu.create_buffer(size=12, usage=usage.INDIRECT | usage.COPY_DST))
        return targets.covered_runs

    def _buffer_group(self, cache: dict[tuple[int, ...], tuple[tuple[Any, ...], Any]],
                      group_layout: Any,
                      resources: list[dict[str, Any]]) -> Any:
        """A bind group of these buffers at bindings 0, 1, ..., kept while the very same
        buffers are bound (the light and material buffers are replaced when they grow). The
        buffers are kept with it: a bind group holds no Python reference to them, and a
        buffer that died could leave its id to a new one, which would find the old group."""
        buffers = tuple(resource["buffer"] for resource in resources)
        key = tuple(id(buffer) for buffer in buffers)
        cached = cache.get(key)
        if cached is None or not all(a is b for a, b in zip(cached[0], buffers)):
            cache.clear()
            cached = cache[key] = (buffers, self.device.device.create_bind_group(
                layout=group_layout, entries=[{"binding": binding, "resource": resource}
                                              for binding, resource in enumerate(resources)]))
        return cached[1]

    def _scene_bind_group(self, geometry: SceneGeometry, colours: Any, uvs: Any) -> Any:
        """Group 0 of the render pass, with `colours` and `uvs` for the vertices the draw
        indexes."""
        return self._buffer_group(self._bind_groups, self.pipelines.scene_layout, [
            {"buffer": self._frame_buffer}, {"buffer": self._lights},
            {"buffer": self._materials, "offset": 0,
             "size": layout.dtype(layout.MATERIAL).itemsize},
            {"buffer": geometry.positions}, {"buffer": geometry.indices},
            {"buffer": colours}, {"buffer": uvs}, {"buffer": self._power_table}])

    def _texture_group(self, texture: np.ndarray | None) -> Any:
        """Group 2: a texture's bind group (uploaded on first use, kept while a scene uses
        it), or the 1x1 white one."""
        key = id(texture) if texture is not None else None
        cached = self._textures.get(key)
        if cached is not None:
            return cached[1]
        texels = texture if texture is not None else np.full((1, 1, 4), 255, np.uint8)
        height, width = texels.shape[:2]
        if max(width, height) > self.device.max_texture_side:
            raise InputError(f"a texture of {width}x{height} is larger than this device takes "
                             f"({self.device.max_texture_side} a side)")
        usage = self._wgpu.TextureUsage
        gpu_texture = self.device.device.create_texture(
            size=(width, height, 1), format="rgba8unorm",
            usage=usage.TEXTURE_BINDING | usage.COPY_DST)
        self.device.queue.write_texture({"texture": gpu_texture}, np.ascontiguousarray(texels),
                                        {"bytes_per_row": 4 * width, "rows_per_image": height},
                                        (width, height, 1))
        group = self.device.device.create_bind_group(
            layout=self.pipelines.texture_layout,
            entries=[{"binding": 0, "resource": gpu_texture.create_view()},
                     {"binding": 1, "resource": self._sampler}])
        self._textures[key] = (texture, group)  # the array kept, so that its id stays its own
        return group

    def _lighting_group(self) -> Any:
        """Frame, lights and materials for the output pass of deferred lighting."""
        return self._buffer_group(self._lighting_groups, self.pipelines.lighting_layout, [
            {"buffer": self._frame_buffer}, {"buffer": self._lights},
            {"buffer": self._material_table}, {"buffer": self._power_table}])

    # ----- per-frame data

    def _write_scene_data(self, scene: Scene, geometry: SceneGeometry, power: str) -> None:
        origin = geometry.origin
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
            row["attenuation"] = (*light.attenuation, 0.0)
            # no cone: cosines -2 and -1, below any angle's, so the fade is always 1
            outer_cos, inner_cos = -2.0, -1.0
            if light.spot_direction is not None:
                row["spot"] = (*light.spot_direction, light.spot_power)
                if light.spot_cone is not None:
                    inner, outer = np.radians(light.spot_cone)
                    outer_cos, inner_cos = np.cos(outer), np.cos(inner)
            row["cone"] = (outer_cos, inner_cos, float(light.shadows), 0.0)
        if lights.nbytes > self._lights.size:
            self._lights = self._uniform(lights.nbytes)
        self._write_uniform(self._lights, lights)

        table = np.zeros(max(len(scene.objects), 1), layout.dtype(layout.MATERIAL))
        for index, (row, obj) in enumerate(zip(table, scene.objects)):
            # w: the object's index, which the colour pass's object output reads
            row["ambient"] = (*obj.material.ambient, float(index))
            # w: the object's first face, by which surface_faces.wgsl tells objects apart
            row["diffuse"] = (*obj.material.diffuse, float(geometry.draws[index].first_face))
            row["specular"] = (*obj.material.specular, obj.material.specpow)
            row["surface"] = (float(obj.material.shadowed), obj.material.reflect,
                              obj.material.transp, obj.material.index)
            row["body"] = (*obj.material.body, obj.material.extinct)
            n, k = obj.material.complex_index()
            row["physical"] = (*n, obj.material.roughness)
            row["extinction"] = (*k, float(obj.material.conductor is not None))
            diffuse_through, highlight_through = obj.material.translucent_light
            row["translucent"] = (*diffuse_through, obj.material.stexp)
            row["transmitted"] = (*highlight_through, 0.0)
        slots = np.zeros((len(table), MATERIAL_STRIDE), np.uint8)
        slots[:, :table.itemsize] = table.view(np.uint8).reshape(len(table), table.itemsize)
        if slots.nbytes > self._materials.size:
            self._materials = self._uniform(slots.nbytes)
        self._write_uniform(self._materials, slots)
        if len(table) <= MAX_DEFERRED_OBJECTS:
            self._write_uniform(self._material_table, table)
        powers = tuple(obj.material.specpow for obj in scene.objects)
        if power == "table" and powers != self._table_powers:
            self._power_table = self._upload(power_table(powers), self._wgpu.BufferUsage.STORAGE)
            self._table_powers = powers

    def _frame_uniform(self, scene: Scene, options: RenderOptions, geometry: SceneGeometry,
                       window: tuple[int, int, int, int]) -> np.ndarray:
        """The frame uniform: the last one again where the camera, the window, the geometry
        and the settings it holds are the same (a frame that moves only a light)."""
        camera = scene.camera
        # (vectors copied as tuples of numbers: a list or array changed in place is new)
        key = (tuple(camera.eye), tuple(camera.look), tuple(camera.up), camera.fov, camera.vfov,
               camera.width, camera.height, camera.projection, camera.view_height,
               None if camera.principal is None else tuple(camera.principal), window,
               tuple(scene.ambient), tuple(scene.background), len(scene.lights),
               tuple(options.wire_colour), options.line_width, tuple(options.cutoff),
               options.maxdepth)
        last = self._last_frame_uniform
        # (the geometry kept with it, so that its id stays its own)
        if last is not None and last[1] is geometry and last[0] == key:
            return last[2]
        frame = self._new_frame_uniform(scene, options, geometry, window)
        self._last_frame_uniform = (key, geometry, frame)
        return frame

    def _new_frame_uniform(self, scene: Scene, options: RenderOptions, geometry: SceneGeometry,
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
        frame["ray_offset"] = ray_offset(geometry)
        frame["orthographic"] = float(camera.orthographic)
        frame["ray_tree"] = (*options.cutoff, options.maxdepth)
        frame["background"] = (*scene.background, 1.0)
        frame["drawn"] = drawn_rectangle(scene.camera, geometry.draws, near, far, window)
        return frame

    def _output_uniform(self, scene: Scene, options: RenderOptions,
                        width: int, height: int) -> np.ndarray:
        output = np.zeros((), layout.dtype(layout.OUTPUT))
        output["background"] = (*scene.background, 1.0)
        output["width"] = width
        output["height"] = height
        output["inverse_gamma"] = 1.0 / options.gamma
        return output

    # ----- drawing

    def _encode_tile(self, scene: Scene, options: RenderOptions, geometry: SceneGeometry,
                     window: tuple[int, int, int, int], *, reset_peak: bool, reduce: bool,
                     to_pixels: bool, colour: bool = True, attributes: str | None = None
                     ) -> FrameTargets:
        """One submit: the render pass, then the output passes asked for, then copies of the
        `attributes` (see attributes.attribute_targets) for readback.

        `reduce` folds the tile's largest channel into the peak (zeroed first with
        `reset_peak`); `to_pixels` normalises into the pixel buffer. Depth and ids are left
        by the colour pass itself; normals, or attributes without `colour`, take an attribute
        pass of their own.
        """
        x, y, width, height = window
        targets = self._targets_for(width, height)
        queue = self.device.queue
        self._write_uniform(self._frame_buffer,
                            self._frame_uniform(scene, options, geometry, window))
        encoder = self.device.device.create_command_encoder()
        targets.recorded_ids = False
        separate = attributes == "surface" or not colour
        if colour:
            self._encode_colour(encoder, scene, options, geometry, targets, reset_peak=reset_peak,
                                reduce=reduce, to_pixels=to_pixels,
                                carried=None if separate else attributes)
        if attributes is not None and separate:
            self._encode_attributes(encoder, scene, geometry, targets, attributes,
                                    smooth=options.mode != "flat")
        if attributes is not None:
            self._encode_attribute_copies(encoder, targets, attributes)
        queue.submit([encoder.finish()])
        if colour and not to_pixels:   # bound, but nothing to read: free for the next tile
            targets.pixel_pool.put_back(targets.readback)
        return targets

    def _encode_colour(self, encoder: Any, scene: Scene, options: RenderOptions,
                       geometry: SceneGeometry, targets: FrameTargets, *, reset_peak: bool,
                       reduce: bool, to_pixels: bool, carried: str | None = None) -> None:
        """The colour pass and its output passes; `carried` "depth" keeps its depth, "ids"
        its depth and each pixel's object and face too."""
        wgpu = self._wgpu
        width, height = targets.width, targets.height
        textured = scene_textured(scene)
        # (the trace mode reads radiosity's vertex colours in its rays, not its surface)
        coloured = geometry.coloured and not (options.radiosity and options.mode == "trace")
        drawing = technique(options.mode, options.interpolation, len(scene.objects),
                            coloured or textured)
        deferred = drawing.deferred
        ids = "" if carried != "ids" else "surface" if deferred and faces_in_surface(
            geometry) else "target"
        targets.recorded_ids = ids == "surface"
        if targets.recorded_ids:
            self._take_recorded(targets)
        # Saturated, gamma 1, the modes drawn in the render pass draw the picture itself.
        picture = (to_pixels and not reduce and not deferred
                   and options.normalise in ("saturate", "clamp") and options.gamma == 1.0)
        self._take_readback(targets, picture)
        view = (self._picture_target(targets)[1] if picture
                else self._source(targets, deferred).view)
        model = scene_model(scene, options)
        queue = self.device.queue
        self._write_uniform(self._output_buffer,
                            self._output_uniform(scene, options, width, height))
        if reset_peak:
            queue.write_buffer(self._peak, 0, np.zeros(4, np.uint32))
        # Deferred lighting tells background by its depth, so the surface target is not
        # cleared: on lavapipe a clear is a pass over the whole target's memory.
        # The picture's target is cleared to the background, the colour target to alpha 0.
        clear = (*np.clip(scene.background, 0.0, 1.0), 1.0) if picture else (0.0, 0.0, 0.0, 0.0)
        attachments = [{"view": view, "clear_value": clear,
                        "load_op": wgpu.LoadOp.load if deferred else wgpu.LoadOp.clear,
                        "store_op": wgpu.StoreOp.store}]
        if ids == "target":
            attachments.append({"view": self._attribute_target(targets, "ids")[1],
                                "clear_value": (-1.0, -1.0, 0.0, 0.0),
                                "load_op": wgpu.LoadOp.clear, "store_op": wgpu.StoreOp.store})
        render_pass = encoder.begin_render_pass(
            color_attachments=attachments,
            depth_stencil_attachment={"view": targets.depth_view, "depth_clear_value": 0.0,
                                      "depth_load_op": wgpu.LoadOp.clear,
                                      "depth_store_op": (wgpu.StoreOp.store
                                                         if deferred or carried
                                                         else wgpu.StoreOp.discard)})
        if geometry.draws:
            self._encode_draws(render_pass, scene, options, geometry, drawing,
                               model if drawing.lit in ("vertex", "fragment") else None, ids,
                               picture)
        render_pass.end()
        if picture:
            texture, _, _, row = self._picture_target(targets)
            encoder.copy_texture_to_buffer(
                {"texture": texture},
                {"buffer": targets.readback, "bytes_per_row": row, "rows_per_image": height},
                (width, height, 1))
            return
        entry_points = (["reduce_peak"] if reduce else []) + (["to_pixels"] if to_pixels else [])
        trace_group, rays, light_groups = None, None, 1
        if options.mode == "trace":
            trace_group = self._trace_group(geometry, scene.solids)
            ranges = light_group_ranges(len(scene.lights),
                                        geometry.light_groups.get(len(scene.lights), 1))
            self._write_uniform(self._light_group_table, light_group_table(ranges))
            light_groups = len(ranges)
            rays = Rays(transparent=any(obj.material.transp > 0.0 for obj in scene.objects),
                        solids=bool(scene.solids), grouped=light_groups > 1)
        self._encode_output(encoder, targets, options, entry_points,
                            model if deferred else None, len(scene.objects),
                            faces=ids == "surface", trace_group=trace_group, rays=rays,
                            light_groups=light_groups)
        if to_pixels and targets.readback is not targets.pixels:
            encoder.copy_buffer_to_buffer(targets.pixels, 0, targets.readback, 0,
                                          width * height * 4)

    def _encode_attributes(self, encoder: Any, scene: Scene, geometry: SceneGeometry,
                           targets: FrameTargets, kind: str, smooth: bool) -> None:
        """The attribute pass into the frame's depth and the `kind`'s targets."""
        wgpu = self._wgpu
        names = attribute_outputs.target_names(kind)
        clears = {"ids": (-1.0, -1.0, 0.0, 0.0), "normal": (0.0, 0.0, 0.0, 0.0)}
        render_pass = encoder.begin_render_pass(
            color_attachments=[{"view": self._attribute_target(targets, name)[1],
                                "clear_value": clears[name], "load_op": wgpu.LoadOp.clear,
                                "store_op": wgpu.StoreOp.store}
                               for name in names if name != "depth"],
            depth_stencil_attachment={"view": targets.depth_view, "depth_clear_value": 0.0,
                                      "depth_load_op": wgpu.LoadOp.clear,
                                      "depth_store_op": wgpu.StoreOp.store})
        if geometry.draws:
            render_pass.set_bind_group(0, self._scene_bind_group(geometry, geometry.colours,
                                                                 geometry.uvs), [0])
            if smooth:
                buffers = geometry.positions, self._normals(geometry), geometry.indices
            else:
                buffers = self._flat_buffers(geometry)[:3]
            render_pass.set_vertex_buffer(0, buffers[0])
            render_pass.set_vertex_buffer(1, buffers[1])
            render_pass.set_index_buffer(buffers[2], wgpu.IndexFormat.uint32)
            for draw in geometry.draws:
                render_pass.set_pipeline(self.pipelines.attributes(
                    draw.culled_from(scene.camera), smooth, kind))
                render_pass.draw_indexed(3 * draw.face_count, 1, 3 * draw.first_face, 0,
                                         draw.object_index)
        render_pass.end()

    def _encode_attribute_copies(self, encoder: Any, targets: FrameTargets, kind: str) -> None:
        """The `kind`'s targets (or what deferred lighting recorded) copied into their
        readback buffers."""
        wgpu = self._wgpu
        if targets.recorded_ids:
            assert targets.recorded is not None
            recorded, readback = targets.recorded
            if readback is not recorded:
                encoder.copy_buffer_to_buffer(recorded, 0, readback, 0, recorded.size)
            return
        for name in attribute_outputs.target_names(kind):
            texture, _, buffer = self._attribute_target(targets, name)
            encoder.copy_texture_to_buffer(
                {"texture": texture,
                 "aspect": wgpu.TextureAspect.depth_only if name == "depth"
                 else wgpu.TextureAspect.all},
                {"buffer": buffer, "offset": 0,
                 "bytes_per_row": attribute_outputs.bytes_per_row(targets.width, name),
                 "rows_per_image": targets.height},
                (targets.width, targets.height, 1))

    def _read_attributes(self, targets: FrameTargets, kind: str,
                         into: dict[str, np.ndarray], window: tuple[int, int, int, int],
                         depth_to: Callable[[np.ndarray, np.ndarray], None],
                         whole: bool = False) -> None:
        """The tile's attribute targets, read back into the picture's arrays `into`; the raw
        depth turned into distances by `depth_to(raw, out)` as it is read. Where the tile is
        the `whole` picture, deferred lighting's record of ids is lent (readback.py), not
        copied."""
        x, y, width, height = window
        if targets.recorded_ids:
            assert targets.recorded is not None and targets.recorded_pool is not None
            buffer, pool, pixels = targets.recorded[1], targets.recorded_pool, width * height
            if whole:   # ids and depth (turned into distances in place) are views of it
                words = pool.lend(buffer, self._wgpu.MapMode.READ).view(np.uint32)
                into["ids"] = words[:2 * pixels].view(np.int32).reshape(height, width, 2)
                into["depth"] = words[2 * pixels:].view(np.float32).reshape(height, width)
                depth_to(into["depth"], into["depth"])
                return
            buffer.map_sync(self._wgpu.MapMode.READ)
            try:
                words = np.frombuffer(buffer.read_mapped(copy=False), np.uint32)
                into["ids"][y:y + height, x:x + width] = \
                    words[:2 * pixels].view(np.int32).reshape(height, width, 2)
                depth_to(words[2 * pixels:].view(np.float32).reshape(height, width),
                         into["depth"][y:y + height, x:x + width])
            finally:
                buffer.unmap()
            pool.put_back(buffer)
            return
        for name in attribute_outputs.target_names(kind):
            buffer = self._attribute_target(targets, name)[2]
            row = attribute_outputs.bytes_per_row(width, name)
            dtype = np.int32 if name == "ids" else np.float32
            buffer.map_sync(self._wgpu.MapMode.READ)
            try:
                data = np.frombuffer(buffer.read_mapped(copy=False), np.uint8)
                rows = data.reshape(height, row)[:, :width * attribute_outputs.TARGET_BYTES[name]]
                tile = into[name][y:y + height, x:x + width]
                if name == "depth":
                    depth_to(rows.view(dtype), tile)
                else:
                    tile[...] = rows.view(dtype).reshape(tile.shape)
            finally:
                buffer.unmap()

    def _encode_draws(self, render_pass: Any, scene: Scene, options: RenderOptions,
                      geometry: SceneGeometry, drawing: Technique, model: Model | None,
                      ids: str = "", picture: bool = False) -> None:
        """Every object's draw with the technique's buffers; the wire frame draws all faces
        (into depth, unless every edge is shown) before any edge. `picture`: into the
        picture's own target."""
        wgpu = self._wgpu
        colours, uvs = geometry.colours, geometry.uvs
        pulled = drawing.vertices == "pulled"
        if ids == "surface":
            positions, _, flat_indices, _, _ = self._flat_buffers(geometry)
            render_pass.set_vertex_buffer(0, positions)
            for slot, buffer in enumerate(self._provoking_buffers(geometry), start=1):
                render_pass.set_vertex_buffer(slot, buffer)
            render_pass.set_index_buffer(flat_indices, wgpu.IndexFormat.uint32)
        elif pulled:
            render_pass.set_bind_group(1, self._polygon_group(geometry, drawing.whole_polygons))
        elif drawing.vertices == "provoking":
            positions, face_data, flat_indices, colours, uvs = self._flat_buffers(geometry)
            render_pass.set_vertex_buffer(0, positions)
            render_pass.set_vertex_buffer(1, face_data)
            render_pass.set_index_buffer(flat_indices, wgpu.IndexFormat.uint32)
        elif drawing.vertices == "indexed":
            render_pass.set_vertex_buffer(0, geometry.positions)
            render_pass.set_vertex_buffer(1, self._normals(geometry))
            render_pass.set_index_buffer(geometry.indices, wgpu.IndexFormat.uint32)
        if not pulled and drawing is not WIREFRAME:
            render_pass.set_bind_group(1, self._empty_group)
        scene_group = self._scene_bind_group(geometry, colours, uvs)
        if drawing is WIREFRAME:
            wire_group, band_starts = self._wire_group(geometry, scene.camera.towards_viewer())
            render_pass.set_bind_group(1, wire_group)
            assert geometry.wire_corners is not None
            for slot, buffer in enumerate(geometry.wire_corners):
                render_pass.set_vertex_buffer(slot, buffer)
            for draw in geometry.draws:
                cull = draw.culled_from(scene.camera) and not options.all_edges
                render_pass.set_pipeline(self.pipelines.render(PipelineKey(
                    drawing, cull, None, all_edges=options.all_edges, picture=picture)))
                render_pass.set_bind_group(0, scene_group, [draw.object_index * MATERIAL_STRIDE])
                render_pass.draw(3 * draw.face_count, 1, 3 * draw.first_face)
            render_pass.set_pipeline(self.pipelines.render(PipelineKey(
                drawing, False, None, "bands", all_edges=options.all_edges, picture=picture)))
            render_pass.draw(6 * band_starts[-1], 1, 0)
            return
        textures = drawn_textures(scene, drawing)
        in_use = {id(texture) for texture in textures if texture is not None} | {None}
        for key in [key for key in self._textures if key not in in_use]:
            del self._textures[key]     # a texture no object draws any more
        for draw in geometry.draws:
            render_pass.set_pipeline(self.pipelines.render(PipelineKey(
                drawing, draw.culled_from(scene.camera), model, coloured=geometry.coloured,
                textured=any(texture is not None for texture in textures), ids=ids,
                picture=picture)))
            render_pass.set_bind_group(0, scene_group, [draw.object_index * MATERIAL_STRIDE])
            render_pass.set_bind_group(2, self._texture_group(textures[draw.object_index]))
            if not pulled:
                render_pass.draw_indexed(3 * draw.face_count, 1, 3 * draw.first_face)
            else:
                render_pass.draw(3 * draw.face_count, 1, 3 * draw.first_face)

    def _encode_output(self, encoder: Any, targets: FrameTargets, options: RenderOptions,
                       entry_points: list[str], model: Model | None,
                       object_count: int = 1, faces: bool = False,
                       trace_group: Any = None, rays: Rays | None = None,
                       light_groups: int = 1, light_group: int = 0) -> None:
        """The output passes (`reduce_peak`, `to_pixels`) over a tile's render target; with a
        `model` they light the deferred surface of the scene's `object_count` objects, in
        its covered runs of rows (COVERED_RUNS).

        To find the peak, the deferred surface is first lit into the lit colours ("colour"),
        which finds the peak as it lights, and then the same runs are encoded from there
        (`encode_runs`). So it is where the trace mode lights its lights in `light_groups`
        passes, each adding its group's light (`light_group`) to the lit colours.
        """
        deferred = model is not None
        faces = faces and deferred
        if deferred and ("reduce_peak" in entry_points
                         or (light_groups > 1 and "colour" not in entry_points)):
            for group in range(light_groups):
                self._encode_output(encoder, targets, options, ["colour"], model, object_count,
                                    faces, trace_group, rays, light_groups, group)
            entry_points = ["encode_runs"] if "to_pixels" in entry_points else []
        elif deferred:   # only the covered runs lit, their count cleared first
            encoder.clear_buffer(self._covered_runs(targets)[0], 0, 4)
            entry_points = [entry for entry_point in entry_points
                            for entry in COVERED_RUNS[entry_point]]
        source = self._source(targets, deferred, faces)
        for entry_point in entry_points:
            compute_pass = encoder.begin_compute_pass()
            traced = deferred and trace_group is not None
            compute_pass.set_pipeline(self.pipelines.output(
                entry_point, normalise_mode_id(options.normalise), options.gamma != 1.0, model,
                max(object_count, 1), faces, rays if traced else None,
                quads=targets.width % 4 == 0))
            compute_pass.set_bind_group(0, source.output_group)
            if deferred:
                compute_pass.set_bind_group(1, self._lighting_group())
            if traced:
                compute_pass.set_bind_group(2, trace_group)
                compute_pass.set_bind_group(3, self._light_group_binding(
                    targets, light_group, light_groups > 1))
            if entry_point in ("light_runs", "colour_runs", "encode_runs"):
                compute_pass.dispatch_workgroups_indirect(self._covered_runs(targets)[1], 0)
            else:
                compute_pass.dispatch_workgroups(*output_workgroups(
                    entry_point, deferred, targets.width, targets.height))
            compute_pass.end()
            if entry_point == "size_runs_dispatch":
                runs, dispatch = self._covered_runs(targets)
                encoder.copy_buffer_to_buffer(runs, 4, dispatch, 0, 12)

    def _light_group_binding(self, targets: FrameTargets, index: int, grouped: bool) -> Any:
        """The traced pass's group 3 (trace.wgsl) for the `index`th group of lights; `grouped`:
        one of several, whose sums it adds to."""
        key = (index, grouped)
        if key not in targets.light_group_bindings:
            if grouped and targets.light_sums is None:
                targets.light_sums = self.device.device.create_buffer(
                    size=targets.width * targets.height * 16,
                    usage=self._wgpu.BufferUsage.STORAGE)
            sums = targets.light_sums if grouped else self._no_light_sums
            targets.light_group_bindings[key] = self.device.device.create_bind_group(
                layout=self.pipelines.light_group_layout,
                entries=[{"binding": 0, "resource": {"buffer": self._light_group_table,
                                                     "offset": index * UNIFORM_OFFSET_ALIGNMENT,
                                                     "size": 16}},
                         {"binding": 1, "resource": {"buffer": self._loop_limit_hits}},
                         {"binding": 2, "resource": {"buffer": sums}}])
        return targets.light_group_bindings[key]

    def _within_loop_limit(self, scenes: Sequence[Scene], options: RenderOptions,
                           run: Callable[[], Any]) -> Any:
        """run()'s result; in the trace mode, run again with the scenes' lights in more
        groups (a pass each) while some pixel's loops ran past llvmpipe's limit, and a
        warning where even the most groups do."""
        if options.mode != "trace":
            return run()
        while True:
            self.device.queue.write_buffer(self._loop_limit_hits, 0, np.zeros(4, np.uint32))
            result = run()
            hits = int(self._read_words(self._loop_limit_hits)[0])
            if hits == 0 or not self._more_light_groups(scenes):
                break
        geometry = self.geometry(scenes[0])
        if hits and not geometry.loop_limit_warned:
            geometry.loop_limit_warned = True
            warnings.warn(f"trace mode: {hits} pixels ran past llvmpipe's limit of 65,535 "
                          "loop steps a pixel, even with their lights lit in groups: their "
                          "shadows or reflections are cut short (a lower maxdepth, a higher "
                          "cutoff or fewer lights keep within it)", SceneWarning, stacklevel=4)
        return result

    def _more_light_groups(self, scenes: Sequence[Scene]) -> bool:
        """Whether the scenes' lights could be split into more groups (and now are)."""
        grew = False
        for scene in scenes:
            geometry = self.geometry(scene)
            count = len(scene.lights)
            groups = geometry.light_groups.get(count, 1)
            most = min(count, MAX_LIGHT_GROUPS)
            if groups < most:
                geometry.light_groups[count] = min(groups * LIGHT_GROUP_GROWTH, most)
                grew = True
        return grew

    def _read_tile(self, targets: FrameTargets, into: np.ndarray | None) -> np.ndarray:
        """The tile's pixels, copied into `into`, or (None: the tile is the whole picture)
        lent as they are (readback.py)."""
        buffer, pool = targets.readback, targets.pixel_pool
        row = targets.width * 4
        if targets.readback_is_picture:   # (rows padded to a multiple of 256 bytes)
            _, _, pool, row = self._picture_target(targets)
            if into is None and row != targets.width * 4:   # a picture of whole rows
                into = np.empty((targets.height, targets.width, 4), np.uint8)
        shape = (targets.height, row // 4, 4)
        if into is None:
            return pool.lend(buffer, self._wgpu.MapMode.READ).reshape(shape)[:, :targets.width]
        buffer.map_sync(self._wgpu.MapMode.READ)
        try:
            into[...] = np.frombuffer(buffer.read_mapped(copy=False), np.uint8).reshape(
                shape)[:, :targets.width]
        finally:
            buffer.unmap()
        pool.put_back(buffer)
        return into

    def tiles(self, width: int, height: int, bytes_per_pixel: int = 4
              ) -> list[tuple[int, int, int, int]]:
        """(x, y, w, h) windows that cover the picture, each within the device's limits for
        buffers of `bytes_per_pixel`."""
        side = min(self.tile_side, self.device.max_texture_side)
        while side * side * max(bytes_per_pixel, 4) > self.device.max_storage_bytes:
            side //= 2
        return [(x, y, min(side, width - x), min(side, height - y))
                for y in range(0, height, side) for x in range(0, width, side)]

    def _frame_tiles(self, scene: Scene, options: RenderOptions, bytes_per_pixel: int = 4
                     ) -> list[tuple[int, int, int, int]]:
        """The tiles of a frame whose outputs take `bytes_per_pixel`: the trace mode's sums
        of groups of lights take 16."""
        grouped = (options.mode == "trace"
                   and self.geometry(scene).light_groups.get(len(scene.lights), 1) > 1)
        return self.tiles(scene.camera.width, scene.camera.height,
                          max(bytes_per_pixel, 16 if grouped else 4))

    def render(self, scene: Scene, options: RenderOptions | None = None,
               size: tuple[int, int] | None = None, outputs: Sequence[str] | None = None,
               peak: float | None = None, **overrides: Any) -> Any:
        """The scene as an (H, W, 4) uint8 array; row 0 is the top of the picture.

        `options` (default scene.options) with any keyword `overrides`, e.g. mode="flat".
        `outputs` (names from attributes.OUTPUTS) returns a dict of those arrays instead:
        "colour" the picture, "depth" (H, W) float32 distances along the view axis (+inf
        where nothing is drawn), "normal" (H, W, 3) float32 unit world-space normals as
        shaded, turned to the viewer (0 where nothing is drawn), "object" (H, W) int32 index
        into scene.objects and "face" the face's index in its mesh (-1 where nothing is
        drawn), "position" (H, W, 3) float64 world points (NaN where nothing is drawn).
        With normalise="sequence", `peak` is the sequence's (see sequence_peak).
        """
        return next(self.frames([scene], options, size, outputs, peak, **overrides))

    def sequence_peak(self, scenes: Sequence[Scene], options: RenderOptions | None = None,
                      **overrides: Any) -> float:
        """The largest linear channel over all the scenes' pictures: the divisor that
        normalise="sequence" gives them. The largest of the peaks of parts of a sequence is
        the peak of the whole, so parts may be reduced apart (on several workers)."""
        options = options if options is not None else scenes[0].options
        options = replace(options, **overrides) if overrides else options
        scenes = self._drawn(scenes, options)
        with self.device.lock:
            self._within_loop_limit(scenes, options, lambda: self._reduce_peak(scenes, options))
            return float(self._read_words(self._peak)[:1].view(np.float32)[0])

    def cast_rays(self, scene: Scene, origins: np.ndarray, directions: np.ndarray,
                  reach: float | np.ndarray = math.inf, any_hit: bool = False) -> RayHits:
        """Rays cast into the scene on the device, through the trace mode's hierarchies (CSG
        solids as the trace mode sees them): for each ray (origins and directions (N, 3),
        world coordinates; directions need not be unit) its nearest hit before `reach` (a
        distance, one or per ray): distance (inf where none), object and face (-1 where
        none). With `any_hit`, only whether anything lies on it before its reach (`hit`),
        which is cheaper."""
        origins = np.asarray(origins, np.float64).reshape(-1, 3)
        directions = np.asarray(directions, np.float64).reshape(-1, 3)
        if origins.shape != directions.shape:
            raise InputError(f"cast_rays needs as many origins as directions, got "
                             f"{len(origins)} and {len(directions)}")
        lengths = np.linalg.norm(directions, axis=1)
        if not (np.all(np.isfinite(origins)) and np.all(np.isfinite(lengths))
                and np.all(lengths > 0.0)):
            raise InputError("cast_rays needs finite origins and directions that are not 0")
        count = len(origins)
        if count > MAX_QUERY_RAYS:
            raise InputError(f"cast_rays takes at most {MAX_QUERY_RAYS} rays at once, got "
                             f"{count}")
        geometry = self.geometry(scene)
        rays = np.zeros((count, 2, 4), np.float32)
        rays[:, 0, :3] = origins - geometry.origin
        rays[:, 0, 3] = np.minimum(np.broadcast_to(reach, (count,)), 3e38)
        rays[:, 1, :3] = directions / lengths[:, None]
        if not count:
            return RayHits(np.zeros(0), np.zeros(0, np.int32), np.zeros(0, np.int32),
                           np.zeros(0, bool))
        usage = self._wgpu.BufferUsage
        with self.device.lock:
            trace_group = self._trace_group(geometry, scene.solids)
            gpu = self.device.device
            answers = gpu.create_buffer(size=16 * count, usage=usage.STORAGE | usage.COPY_SRC)
            readback = gpu.create_buffer(size=16 * count, usage=usage.MAP_READ | usage.COPY_DST)
            group = gpu.create_bind_group(layout=self.pipelines.query_layout, entries=[
                {"binding": 0, "resource": {"buffer": self._upload(rays, usage.STORAGE)}},
                {"binding": 1, "resource": {"buffer": answers}}])
            encoder = gpu.create_command_encoder()
            compute_pass = encoder.begin_compute_pass()
            compute_pass.set_pipeline(self.pipelines.ray_query(
                "any_hits" if any_hit else "nearest_hits", bool(scene.solids)))
            compute_pass.set_bind_group(0, group)
            compute_pass.set_bind_group(1, self._empty_group)
            compute_pass.set_bind_group(2, trace_group)
            workgroups = -(-count // QUERY_WORKGROUP)
            compute_pass.dispatch_workgroups(min(workgroups, 65535), -(-workgroups // 65535))
            compute_pass.end()
            encoder.copy_buffer_to_buffer(answers, 0, readback, 0, 16 * count)
            self.device.queue.submit([encoder.finish()])
            readback.map_sync(self._wgpu.MapMode.READ)
            try:
                words = np.frombuffer(readback.read_mapped(), np.uint32).reshape(count, 4)
            finally:
                readback.unmap()
        hit = words[:, 3] == 1 if not any_hit else words[:, 0] == 1
        if any_hit:
            none = np.full(count, -1, np.int32)
            return RayHits(np.where(hit, np.nan, np.inf), none, none, hit)
        distance = np.where(hit, words[:, 0].view(np.float32).astype(np.float64), np.inf)
        return RayHits(distance, np.where(hit, words[:, 2], -1).astype(np.int32),
                       np.where(hit, words[:, 1] - self._first_faces(geometry)[
                           np.where(hit, words[:, 2], 0)], -1).astype(np.int32), hit)

    @staticmethod
    def _first_faces(geometry: SceneGeometry) -> np.ndarray:
        """Each object's first face among the scene's faces, by the object's index."""
        first = np.zeros(max([draw.object_index for draw in geometry.draws], default=0) + 1,
                         np.int64)
        for draw in geometry.draws:
            first[draw.object_index] = draw.first_face
        return first

    def radiosity(self, scene: Scene, options: RenderOptions | None = None,
                  progress: Callable[[float, int], None] | None = None) -> Solution:
        """The scene's radiosity solution with the options' patch size and residual, kept
        for the scene's geometry, materials and lights: frames that move only the eye (or
        change the mode) reuse it."""
        options = options if options is not None else scene.options
        key = (tuple(id(obj.mesh) for obj in scene.objects),
               repr([(obj.material.diffuse, obj.material.emit) for obj in scene.objects]),
               repr(scene.lights), options.patch_size, options.residual, options.elements)
        kept = self._solutions.get(key)
        if kept is None:
            with self.device.lock:
                solution = solve(scene, options.patch_size, options.residual,
                                 elements_cut=options.elements,
                                 device=self.device, progress=progress)
            # the last scene's (an interrupted one too: the picture shows what it has), its
            # meshes kept with it so that their ids stay theirs
            kept = (scene.objects, solution)
            self._solutions = {key: kept}
        return kept[1]

    def _drawn(self, scenes: Sequence[Scene], options: RenderOptions) -> list[Scene]:
        """The scenes as drawn: with radiosity, each from its solution (radiosity_scene)."""
        if not options.radiosity:
            return list(scenes)
        drawn = []
        for scene in scenes:
            solution = self.radiosity(scene, options)
            key = (id(solution), options.mode == "trace",
                   tuple(id(obj.material) for obj in scene.objects))
            kept = self._radiosity_objects.get(key)
            if kept is None:   # (the solution and materials kept, so that their ids stay theirs)
                kept = ((solution, [obj.material for obj in scene.objects]),
                        radiosity_scene(scene, solution, options.mode).objects)
                self._radiosity_objects = {key: kept}
            drawn.append(replace(scene, objects=kept[1]))
        return drawn

    def frames(self, scenes: Sequence[Scene], options: RenderOptions | None = None,
               size: tuple[int, int] | None = None, outputs: Sequence[str] | None = None,
               peak: float | None = None, **overrides: Any) -> Iterator[Any]:
        """Each scene's picture in turn (or with `outputs`, as `render` says, its dict of
        arrays), on this one device (meshes uploaded once).

        With normalise="sequence" every frame is first rendered to linear colour to find the
        largest value over the whole sequence, then rendered again and divided by it: one
        divisor for all frames, so nothing pulses as the lights move; a `peak` given (from
        sequence_peak of the whole sequence) skips that first pass.
        """
        if not scenes:
            return
        options = options if options is not None else scenes[0].options
        if overrides:
            options = replace(options, **overrides)
        asked = None if outputs is None else attribute_outputs.checked_outputs(outputs,
                                                                               options.mode)
        if asked and {"object", "face"} & set(asked) and not self.device.primitive_index:
            raise DeviceError("this Vulkan device does not number primitives (WebGPU's "
                              "primitive-index feature): the object and face outputs need it")
        if not scenes[0].lights and scenes[0].objects and options.mode != "wireframe" \
                and not options.radiosity and (asked is None or "colour" in asked):
            warnings.warn("the scene has no light: only the ambient term shows (add lights, or "
                          "frame it with wgshade.frame(), which adds the default ones)",
                          SceneWarning, stacklevel=3)
        _warn_of_radiosity(scenes[0], options)
        if size is not None:
            check_size(*size)
            scenes = [replace(scene, camera=scene.camera.with_size(*size)) for scene in scenes]
        scenes = self._drawn(scenes, options)
        if options.normalise == "sequence" and peak is None and len(scenes) == 1:
            options = replace(options, normalise="frame")   # its own peak: one pass, not two
        try:
            peak_words = None
            if options.normalise == "sequence" and (asked is None or "colour" in asked):
                if peak is None:
                    peak = self.sequence_peak(scenes, options)
                peak_words = np.zeros(4, np.uint32)
                peak_words[:1] = np.array([peak], np.float32).view(np.uint32)
            for scene in scenes:
                # Each frame holds the device alone; between frames others may draw, so the
                # sequence's peak is written back before each of its frames.
                with self.device.lock:
                    if peak_words is not None:
                        self.device.queue.write_buffer(self._peak, 0, peak_words)
                    frame = self._render_frame(scene, options, asked)
                yield frame
        except self._wgpu.GPUError as error:
            if "lost" in str(error):
                raise DeviceError("the Vulkan device was lost; make a new Renderer (with "
                                  "wgshade.gpu.device.create_device()) to go on") from None
            raise

    def _sampled_frame(self, scene: Scene, options: RenderOptions,
                       outputs: tuple[str, ...] | None) -> Any:
        """The picture as the mean of samples x samples pictures, each drawn with the camera
        moved by a sub-pixel offset (sample_offsets); other outputs from the pixel centres."""
        single = replace(options, samples=1)
        total = None
        for dx, dy in sample_offsets(options.samples, options.jitter):
            cx, cy = scene.camera.principal or ((scene.camera.width - 1) / 2.0,
                                                (scene.camera.height - 1) / 2.0)
            # moving the principal point by -s samples each pixel at its centre + s
            moved = replace(scene, camera=replace(scene.camera, principal=(cx - dx, cy - dy)))
            picture = self._render_frame(moved, single).astype(np.float64)
            total = picture if total is None else total + picture
        assert total is not None
        image = np.floor(total / options.samples ** 2 + 0.5).astype(np.uint8)
        if outputs is None:
            return image
        rest = tuple(name for name in outputs if name != "colour")
        result = self._render_frame(scene, single, rest) if rest else {}
        return {name: image if name == "colour" else result[name] for name in outputs}

    def _reduce_peak(self, scenes: Sequence[Scene], options: RenderOptions) -> None:
        """The largest channel over every tile of every scene, left in the peak buffer."""
        first = True
        for scene in scenes:
            geometry = self.geometry(scene)
            self._write_scene_data(scene, geometry, options.power)
            for window in self._frame_tiles(scene, options):
                self._encode_tile(scene, options, geometry, window, reset_peak=first,
                                  reduce=True, to_pixels=False)
                first = False

    def _read_words(self, buffer: Any) -> np.ndarray:
        """The first four words of `buffer` (the peak's, the loop limit's), read back."""
        encoder = self.device.device.create_command_encoder()
        encoder.copy_buffer_to_buffer(buffer, 0, self._peak_readback, 0, 16)
        self.device.queue.submit([encoder.finish()])
        self._peak_readback.map_sync(self._wgpu.MapMode.READ)
        try:
            return np.frombuffer(self._peak_readback.read_mapped(copy=False), np.uint32).copy()
        finally:
            self._peak_readback.unmap()

    def _render_frame(self, scene: Scene, options: RenderOptions,
                      outputs: tuple[str, ...] | None = None) -> Any:
        """The picture, or with `outputs` the dict of the arrays asked for."""
        if options.samples > 1 and (outputs is None or "colour" in outputs):
            return self._sampled_frame(scene, options, outputs)
        return self._within_loop_limit([scene], options,
                                       lambda: self._render_sample(scene, options, outputs))

    def _render_sample(self, scene: Scene, options: RenderOptions,
                       outputs: tuple[str, ...] | None) -> Any:
        """_render_frame()'s picture or arrays, from one sample a pixel."""
        width, height = scene.camera.width, scene.camera.height
        colour = outputs is None or "colour" in outputs
        kind = None if outputs is None else attribute_outputs.attribute_targets(outputs)
        names = attribute_outputs.target_names(kind) if kind is not None else ()
        windows = self._frame_tiles(scene, options,
                                    4 if kind is None else attribute_outputs.KIND_BYTES[kind])
        # `frame` needs the peak of the whole picture before any tile is normalised: in one
        # submit when the picture is one tile, otherwise in a first pass over the tiles.
        reduce_in_place = options.normalise == "frame" and len(windows) == 1
        if colour and options.normalise == "frame" and not reduce_in_place:
            self._reduce_peak([scene], options)
        geometry = self.geometry(scene)
        self._write_scene_data(scene, geometry, options.power)
        whole = len(windows) == 1   # one tile: its buffers are lent, not copied
        image = np.empty((height, width, 4), np.uint8) if colour and not whole else None
        shapes = {"depth": (height, width), "ids": (height, width, 2),
                  "normal": (height, width, 4)}
        attributes = {name: np.empty(shapes[name], np.int32 if name == "ids" else np.float32)
                      for name in names}   # (ids lent, where the record is, in one tile)
        near, far = depth_range(scene.camera, geometry.draws) if kind else (1.0, math.inf)

        def depth_to(raw: np.ndarray, out: np.ndarray) -> None:
            attribute_outputs.linear_depth(raw, scene.camera, near, far, out)

        for window in windows:
            x, y, tile_width, tile_height = window
            targets = self._encode_tile(scene, options, geometry, window,
                                        reset_peak=reduce_in_place, reduce=reduce_in_place,
                                        to_pixels=colour, colour=colour, attributes=kind)
            if colour and whole:
                image = self._read_tile(targets, None)
            elif colour:
                self._read_tile(targets, image[y:y + tile_height, x:x + tile_width])
            if kind is not None:
                self._read_attributes(targets, kind, attributes, window, depth_to, whole)
        if outputs is None:
            return image
        return attribute_outputs.frame_outputs(outputs, image, attributes, scene.camera)


_renderer: Renderer | None = None
_renderer_lock = threading.Lock()


def default_renderer() -> Renderer:
    """The process-wide Renderer that `render` uses. Threads may share it: their frames take
    turns on the device."""
    global _renderer
    with _renderer_lock:
        if _renderer is None:
            _renderer = Renderer()
        return _renderer
