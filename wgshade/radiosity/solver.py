"""Radiosity: the notes' colour bleeding, the diffuse interreflection that the ambient term
stands in for, solved on the device.

Each object's faces are cut into patches of about the patch size (the same cut for every
face of an object, so that neighbours share their edges' vertices), each patch into 2 x 2
elements, and 4 x 4 where the first pass shows the solution bending (refined). Every element obeys L_i = emit_i + rho_i sum_j F_ij L_j
(radiances in pixel units, per channel; rho the surface's diffuse colour). The point and
spot lights and the lights at infinity are the first shot: their direct diffuse light at
each element's centre, with shadows. Then progressive refinement (Cohen, Chen, Wallace and
Greenberg 1988) shoots the patches with the most unshot energy to every element, those
within SHOOT_SHARE of the most in one pass, with form factors cast as rays (Wallace,
Elmquist and Haines 1989) through a bounding volume hierarchy of the scene's triangles that
can block a ray, until the unshot energy is under `residual` of what the emitters and
lights put in (wgsl/radiosity/radiosity.wgsl). A far, dim shooter's visibility from a patch cut 4 x 4
is decided by 4 of its elements' rays where they agree (PROBED_LIGHT).

The solution is shown through the meshes' vertex colours: radiosity_scene() gives each
object its elements' mesh (coarse elements split where they meet finer ones: no
T-junctions), each vertex the area-weighted mean of the elements round it (each element its
own in flat shading), and the illumination model takes that colour as the
point's ambient and diffuse light (RADIOSITY): the lights add only their highlights.
"""

from __future__ import annotations

import math
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from wgshade.geometry.mesh import face_cross_products, vertex_normals
from wgshade.geometry.refine import barycentric_grid, split_at_midpoints, subdivided, welded
from wgshade.model import illumination
from wgshade.scene.errors import InputError, SceneWarning
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.options import check_radiosity
from wgshade.trace import bvh

# The default patch size: this share of the scene's diagonal.
DEFAULT_PATCH_SHARE = 1.0 / 12.0
# Patches shoot, elements receive: each patch is cut into 2 x 2 elements, and 4 x 4 where
# the first pass shows the solution bending (refined). Shooters, not receivers, set most of
# the cost: 4 x 4 elements of 120 mm patches take a quarter of the form factors and shots of
# 2 x 2 elements of 60 mm patches, elements of the same size.
ELEMENT_LEVELS = (2, 4)
FINEST_LEVEL = ELEMENT_LEVELS[-1]
# a patch's places on the device (its factors from a shooter whole vec4us of 8 16-bit floats:
# the finest level a multiple of 4)
ELEMENTS_PER_PATCH = FINEST_LEVEL ** 2
# A patch is cut finer where an element's value, clamped to 0..1, differs by more than this
# from the mean of its corners' (the averages of the elements round them): about 2.5 of 255
# levels.
REFINE_ERROR = 0.01
MAX_LEVEL = 64                    # segments an edge at most, per object
# A far shooter's factors to a patch cut 4 x 4 are decided by 4 of its elements' rays (the
# probes) where they agree and the shooter brings an element at most this much light (pixel
# units, a quarter of a level): as hierarchical radiosity links coarsely where B F is small
# (Hanrahan, Salzman and Aupperle 1991). The probes can miss a shadow's edge between them;
# 0 traces every element.
PROBED_LIGHT = 0.25 / 255.0
SAMPLE_LEVEL = 4                  # the shooter sampled at 4^2 = 16 points
# Every patch with at least this share of the most unshot energy shoots in the same pass, up
# to MAX_SHOOTERS of them; PASSES_PER_SUBMIT passes go in one submit, the unshot energy read
# between submits.
SHOOT_SHARE = 0.5
MAX_SHOOTERS = 1024
PASSES_PER_SUBMIT = 8
RAY_OFFSET = 1e-4                 # of the scene's size, as the trace mode's
PLANE_TOLERANCE = 1e-6            # of the scene's size: a point this near a plane is on it
OCCLUDER_TEST_LIMIT = 5e7         # triangles x points tested for blocking nothing, at most
# Each patch's form factors to every element are kept (a patch shoots several times) where they
# take at most this much memory.
FACTOR_BYTES = 256 << 20
# Else each pass casts its shooters' factors again, into at most this much memory.
SCRATCH_BYTES = 256 << 20
ELEMENT_DTYPE = np.dtype([(name, "<f4", (4,)) for name in
                          ("a", "b", "c", "centre", "normal", "reflectance")])


@dataclass
class Elements:
    """The scene's elements (E triangles), object by object in the scene's order, each
    patch's (level^2 of them) consecutive, and the picture's meshes of them."""

    patch_corners: np.ndarray  # (P, 3, 3)
    patch_normals: np.ndarray  # (P, 3) unit
    patch_areas: np.ndarray    # (P,)
    levels: np.ndarray         # (P,) each patch cut into level x level elements
    patch_of: np.ndarray       # (E,) each element's patch
    patch_starts: np.ndarray   # (objects + 1,) each object's first patch
    corners: np.ndarray        # (E, 3, 3)
    normals: np.ndarray        # (E, 3) unit
    areas: np.ndarray          # (E,)
    reflectance: np.ndarray    # (E, 3) rho
    emission: np.ndarray       # (E, 3)
    # each object's elements as a mesh, split where a coarse element meets finer ones (no
    # T-junctions), with the element each of its faces is part of
    meshes: list[Mesh]
    shown_from: list[np.ndarray]
    starts: np.ndarray         # (objects + 1,) each object's first element
    # (T, 3, 3) those of the scene's own triangles, uncut, that can block a visibility ray:
    # the elements lie on them, so they block the same rays as the elements would
    occluders: np.ndarray

    @property
    def centres(self) -> np.ndarray:
        return self.corners.mean(axis=1)

    @property
    def slots(self) -> np.ndarray:
        """(E,) each element's place on the device: ELEMENTS_PER_PATCH places a patch."""
        firsts = np.searchsorted(self.patch_of, np.arange(len(self.patch_areas)))
        return self.patch_of * ELEMENTS_PER_PATCH + np.arange(len(self.patch_of)) \
            - firsts[self.patch_of]


@dataclass
class Solution:
    """The radiosity of each element, and how far the solve went."""

    elements: Elements
    radiosity: np.ndarray      # (E, 3)
    direct: np.ndarray         # (E, 3): the lights' first shot, emission excluded
    residual: float            # unshot energy left, as a share of what was put in
    shots: int
    interrupted: bool = False
    # each object's mesh coloured with the solution and its colours' scale, by how it is
    # shown ("flat": per element, "smooth": per vertex), made once (uploaded once)
    shown: dict[str, list[tuple[Mesh, float]]] = field(default_factory=dict)


def patch_size(scene: Scene, size: float | None) -> float:
    if size is None:
        low, high = scene.bounds()
        return max(float(np.linalg.norm(high - low)), 1e-12) * DEFAULT_PATCH_SHARE
    if not (math.isfinite(size) and size > 0.0):
        raise InputError(f"patch size must be a number above 0, got {size!r}")
    return float(size)


def _frames(meshes: list[Mesh]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The meshes' faces, one after another: corners (F, 3, 3), unit normals, areas."""
    if not meshes:
        return np.zeros((0, 3, 3)), np.zeros((0, 3)), np.zeros(0)
    corners = np.concatenate([mesh.vertices[mesh.faces] for mesh in meshes])
    cross = np.concatenate([face_cross_products(mesh.vertices, mesh.faces) for mesh in meshes])
    length = np.linalg.norm(cross, axis=1)
    return corners, cross / np.maximum(length, 1e-300)[:, None], length / 2.0


def mesh_elements(scene: Scene, size: float, levels: np.ndarray | int | None = None
                  ) -> Elements:
    """Each object cut into patches no longer a side than `size` (within MAX_LEVEL), each
    patch p into levels[p]^2 elements (one level for all where a number,
    ELEMENT_LEVELS[0]^2 where not given)."""
    patch_meshes = []
    for obj in scene.objects:
        edges = np.diff(obj.mesh.vertices[obj.mesh.faces][:, [0, 1, 2, 0]], axis=1)
        longest = float(np.linalg.norm(edges, axis=-1).max()) if len(obj.mesh.faces) else 0.0
        level = int(min(max(math.ceil(longest / size), 1), MAX_LEVEL))
        patch_meshes.append(subdivided(obj.mesh, level))
    patch_corners, patch_normals, patch_areas = _frames(patch_meshes)
    count = len(patch_corners)
    if levels is None:
        levels = ELEMENT_LEVELS[0]
    levels = np.full(count, levels) if np.isscalar(levels) else np.asarray(levels)
    corner_normals = (np.concatenate([vertex_normals(mesh)[mesh.faces] for mesh in patch_meshes])
                      if count else np.zeros((0, 3, 3)))
    firsts = np.concatenate([[0], np.cumsum(levels ** 2)]).astype(np.int64)
    patch_of = np.repeat(np.arange(count), levels ** 2)
    corners = np.zeros((len(patch_of), 3, 3))
    smooth = np.zeros((len(patch_of), 3, 3))   # the normals at the elements' corners
    for level in np.unique(levels):
        chosen = np.nonzero(levels == level)[0]
        weights = barycentric_grid(int(level))
        weights = weights[0][weights[1]]                                 # (level^2, 3, 3)
        at = (firsts[chosen][:, None] + np.arange(level * level)[None]).reshape(-1)
        corners[at] = np.einsum("skc,pcd->pskd", weights, patch_corners[chosen]).reshape(-1, 3, 3)
        smooth[at] = np.einsum("skc,pcd->pskd", weights, corner_normals[chosen]).reshape(-1, 3, 3)
    patch_starts = np.concatenate([[0], np.cumsum([len(m.faces) for m in patch_meshes])])
    starts = firsts[patch_starts.astype(np.int64)]
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    object_of = np.repeat(np.arange(len(scene.objects)), np.diff(starts))
    meshes, shown_from = [], []
    for index, obj in enumerate(scene.objects):
        mine = slice(starts[index], starts[index + 1])
        mine_levels = levels[patch_starts[index]:patch_starts[index + 1]]
        mesh, origins = _element_mesh(corners[mine], smooth[mine], obj.mesh.name,
                                      len(np.unique(mine_levels)) > 1)
        meshes.append(mesh)
        shown_from.append(starts[index] + origins)
    per_object = np.array([(obj.material.diffuse, obj.material.emit) for obj in scene.objects],
                          np.float64).reshape(-1, 2, 3)
    return Elements(patch_corners=patch_corners, patch_normals=patch_normals,
                    patch_areas=patch_areas, levels=levels, patch_of=patch_of,
                    patch_starts=patch_starts, corners=corners,
                    normals=patch_normals[patch_of], areas=np.linalg.norm(cross, axis=1) / 2,
                    reflectance=per_object[object_of, 0], emission=per_object[object_of, 1],
                    meshes=meshes, shown_from=shown_from, starts=starts,
                    occluders=occluders(scene))


def _element_mesh(corners: np.ndarray, normals: np.ndarray, name: str | None,
                  mixed: bool) -> tuple[Mesh, np.ndarray]:
    """The elements (n, 3, 3) with their corners' normals as one welded mesh and, for each
    of its faces, its element: where elements of two sizes meet (`mixed`), a coarse one is
    split at the finer ones' corners on its edges, so that the picture has no T-junction."""
    faces = np.arange(3 * len(corners)).reshape(-1, 3)
    extent = float(np.ptp(corners.reshape(-1, 3), axis=0).max()) if len(corners) else 1.0
    unit = normals.reshape(-1, 3) / np.maximum(
        np.linalg.norm(normals.reshape(-1, 3), axis=1, keepdims=True), 1e-300)
    points, point_normals, faces = welded(corners.reshape(-1, 3), unit, faces, extent)
    mesh = Mesh(points, faces, point_normals.astype(np.float32), name)
    if not mixed:
        return mesh, np.arange(len(faces))
    return split_at_midpoints(mesh)


def refined(elements: Elements, radiosity: np.ndarray) -> np.ndarray:
    """The patches to cut finer: those not yet at FINEST_LEVEL with an element whose value
    (clamped to 0..1) differs by more than REFINE_ERROR from the mean of its corners' in the
    picture (the area-weighted means of the elements round them, as gouraud draws them):
    where the solution bends, as at a shadow's edge, not where it only slopes."""
    values = np.clip(radiosity, 0.0, 1.0)
    error = np.zeros(len(values))
    for mesh, faces_elements in zip(elements.meshes, elements.shown_from):
        at_vertices = vertex_radiosity(mesh, values[faces_elements])
        off = np.abs(values[faces_elements] - at_vertices[mesh.faces].mean(axis=1)).max(axis=1)
        np.maximum.at(error, faces_elements, off)
    worst = np.zeros(len(elements.patch_areas))
    np.maximum.at(worst, elements.patch_of, error)
    return np.nonzero((worst > REFINE_ERROR) & (elements.levels < FINEST_LEVEL))[0]


def occluders(scene: Scene) -> np.ndarray:
    """(T, 3, 3): the scene's triangles that can lie across a ray between two of its points
    or from one to a light. A triangle with all of them on one side of its plane cannot
    (the ray stays on that side), as a room's walls block nothing inside the room; rays
    through a tree of the rest (in the Cornell box, the blocks and the lamp: 22 triangles of
    32) cost a fraction. Points within rounding (PLANE_TOLERANCE of the scene's size) of the
    plane count as on it."""
    triangles, normals, _ = _frames([obj.mesh for obj in scene.objects])
    if not len(triangles):
        return triangles
    points = [mesh.vertices for mesh in (obj.mesh for obj in scene.objects)]
    low, high = scene.bounds()
    size = max(float(np.max(high - low)), 1e-12)
    for light in scene.lights:
        if light.position is not None:
            points.append(np.asarray(light.position, np.float64)[None])
        elif light.direction is not None:   # as far off as the light is, near enough
            points.append(((low + high) / 2 + 1e6 * size * np.asarray(light.direction))[None])
    points = np.concatenate(points).astype(np.float64)
    if len(triangles) * len(points) > OCCLUDER_TEST_LIMIT:
        return triangles
    tolerance = PLANE_TOLERANCE * size
    blocks = np.zeros(len(triangles), bool)
    for start in range(0, len(triangles), 256):
        chunk = slice(start, start + 256)
        heights = np.einsum("tpc,tc->tp", points[None] - triangles[chunk, None, 0],
                            normals[chunk])
        blocks[chunk] = (heights.min(axis=1) < -tolerance) & (heights.max(axis=1) > tolerance)
    return triangles[blocks]


def _probe_elements(level: int) -> list[int]:
    """The elements of a patch cut level x level whose visibility decides a far shooter's for
    all of them where they agree: the three at its corners and the one at its centroid."""
    weights, triangles = barycentric_grid(level)
    centroids = weights[triangles].mean(axis=1)
    aims = np.concatenate([np.eye(3), np.full((1, 3), 1.0 / 3.0)])
    return [int(np.argmin(np.linalg.norm(centroids - aim, axis=1))) for aim in aims]


def _sample_weights(level: int) -> np.ndarray:
    """Barycentric weights (level^2, 4) of the centroids of a triangle cut level x level."""
    weights, triangles = barycentric_grid(level)
    centroids = weights[triangles].mean(axis=1)
    return np.concatenate([centroids, np.zeros((len(centroids), 1))], axis=1).astype(np.float32)


# the passes dispatched from the solver's indirect buffer, 16 bytes apart
INDIRECT = ("cast_factors", "trace_deferred")


class Solver:
    """The device's side of a solve: the elements, their hierarchy, and the passes."""

    def __init__(self, elements: Elements, device: Any = None) -> None:
        import wgpu

        from wgshade.gpu.composer import compose
        from wgshade.gpu.device import get_device

        self._wgpu = wgpu
        self.device = device or get_device()
        gpu = self.device.device
        if len(elements.areas) == 0:
            raise InputError("radiosity needs a scene with surfaces")
        patches = len(elements.patch_areas)
        count = patches * ELEMENTS_PER_PATCH
        # how far off a surface its visibility rays start, direct light's and the shots'
        self.ray_offset = RAY_OFFSET * float(np.ptp(elements.corners.reshape(-1, 3),
                                                    axis=0).max())
        self.samples = _sample_weights(SAMPLE_LEVEL)
        solve = np.array([count, len(self.samples), 0, patches], np.uint32)
        solve[2] = np.float32(self.ray_offset).view(np.uint32)
        table, patch_table = self._tables(elements)
        hierarchy = bvh.build(elements.occluders.astype(np.float32))
        usage = wgpu.BufferUsage
        storage = usage.STORAGE | usage.COPY_DST | usage.COPY_SRC

        def buffer(data: np.ndarray, kind: int = storage) -> Any:
            return gpu.create_buffer_with_data(data=np.ascontiguousarray(data), usage=kind)

        self.count = count
        self.radiosity = buffer(np.zeros((count, 4), np.float32))
        self.unshot = buffer(np.zeros((count, 4), np.float32))
        self.shots = buffer(np.zeros(12 + 6 * MAX_SHOOTERS, np.uint32))
        # the factor pass's workgroups, then trace_deferred's
        self._groups = gpu.create_buffer(size=32, usage=usage.INDIRECT | usage.COPY_DST)
        self.rays = buffer(np.zeros(8, np.float32))
        self.blocked = buffer(np.zeros(1, np.uint32))
        self._fixed = [buffer(solve, usage.UNIFORM), buffer(table), None, None, self.shots,
                       buffer(self.samples)]
        self._patches = buffer(patch_table)
        # each patch's form factors to every element, kept where they fit; else a pass's
        row_bytes = 2 * ELEMENTS_PER_PATCH * len(patch_table)   # (16-bit floats)
        room = min(FACTOR_BYTES, self.device.max_storage_bytes)
        self.keep_factors = row_bytes * len(patch_table) <= room
        rows = len(patch_table) if self.keep_factors else max(1, min(
            MAX_SHOOTERS, min(SCRATCH_BYTES, self.device.max_storage_bytes) // row_bytes))
        self._factors = gpu.create_buffer(size=rows * row_bytes, usage=usage.STORAGE)
        self._factored = buffer(np.zeros(len(patch_table), np.uint32))
        self._refined = buffer(np.zeros(1, np.uint32))   # the patches cut anew (refine)
        # the pairs whose elements are traced one by one, room for a pass's every pair (those
        # cast: a pass has at most MAX_SHOOTERS shooters, and no more than `rows`)
        capacity = min(MAX_SHOOTERS, rows) * patches
        self._deferred = gpu.create_buffer(size=4 * (2 + capacity), usage=usage.STORAGE)
        code = compose(("radiosity",), {"LEAF_SIZE": str(bvh.LEAF_SIZE),
                                             "PROBES": ", ".join(f"{k}u" for k in
                                                                 _probe_elements(FINEST_LEVEL)),
                                             "ELEMENTS_PER_PATCH": str(ELEMENTS_PER_PATCH),
                                             "MAX_SHOOTERS": str(MAX_SHOOTERS),
                                             "SHOOT_SHARE": repr(float(SHOOT_SHARE))})
        module = gpu.create_shader_module(label="wgshade radiosity", code=code)
        compute = wgpu.ShaderStage.COMPUTE
        kinds = ["uniform", "read-only-storage", "storage", "storage", "storage",
                 "read-only-storage", "read-only-storage", "storage", "read-only-storage",
                 "storage", "storage", "read-only-storage", "storage"]
        self._layout = gpu.create_bind_group_layout(entries=[
            {"binding": binding, "visibility": compute, "buffer": {"type": kind}}
            for binding, kind in enumerate(kinds)])
        bvh_layout = gpu.create_bind_group_layout(entries=[
            {"binding": binding, "visibility": compute,
             "buffer": {"type": "read-only-storage"}} for binding in range(2)])
        empty_layout = gpu.create_bind_group_layout(entries=[])
        pipeline_layout = gpu.create_pipeline_layout(bind_group_layouts=[
            self._layout, empty_layout, bvh_layout])
        self._empty = gpu.create_bind_group(layout=empty_layout, entries=[])
        constants = {"KEEP_FACTORS": 1 if self.keep_factors else 0, "FACTOR_ROWS": rows,
                     "DEFERRED_CAPACITY": capacity, "PROBED_LIGHT": PROBED_LIGHT}
        self._pipelines = {name: gpu.create_compute_pipeline(
            layout=pipeline_layout, compute={"module": module, "entry_point": name,
                                             "constants": constants})
            for name in ("select_shooters", "cast_factors", "size_deferred", "trace_deferred",
                         "recast_factors", "shoot", "visibility")}
        self._bvh_group = gpu.create_bind_group(layout=bvh_layout, entries=[
            {"binding": k, "resource": {"buffer": buffer(data)}}
            for k, data in enumerate((hierarchy.nodes, hierarchy.triangles))])
        self._group: Any = None

    def _tables(self, elements: Elements) -> tuple[np.ndarray, np.ndarray]:
        """The device's elements, ELEMENTS_PER_PATCH places a patch (those a patch does not
        fill have no area and reflect nothing), and its patches, each with its count of
        elements."""
        self.elements = elements
        self.slots = elements.slots
        table = np.zeros(len(elements.patch_areas) * ELEMENTS_PER_PATCH, ELEMENT_DTYPE)
        table["centre"][:, :3] = np.repeat(elements.patch_corners.mean(axis=1),
                                           ELEMENTS_PER_PATCH, axis=0)
        table["normal"][:, :3] = np.repeat(elements.patch_normals, ELEMENTS_PER_PATCH, axis=0)
        placed = table[self.slots]
        placed["a"][:, :3], placed["b"][:, :3], placed["c"][:, :3] = (
            elements.corners[:, k] for k in range(3))
        placed["a"][:, 3] = elements.areas
        placed["centre"][:, :3] = elements.centres
        placed["reflectance"][:, :3] = elements.reflectance
        table[self.slots] = placed
        self.areas = np.zeros(len(table))
        self.areas[self.slots] = elements.areas
        patch_table = np.zeros((len(elements.patch_corners), 4, 4), np.float32)
        patch_table[:, :3, :3] = elements.patch_corners
        patch_table[:, 0, 3] = elements.patch_areas
        patch_table[:, 3, :3] = elements.patch_normals
        patch_table[:, 3, 3] = elements.levels ** 2
        return table, patch_table

    def refine(self, elements: Elements, patches: np.ndarray) -> None:
        """The same patches cut into `elements`, those listed cut anew: their form factors
        from the patches that have shot are cast again."""
        table, patch_table = self._tables(elements)
        gpu = self.device.device
        gpu.queue.write_buffer(self._fixed[1], 0, table)
        gpu.queue.write_buffer(self._patches, 0, patch_table)
        self._refined = gpu.create_buffer_with_data(
            data=np.ascontiguousarray(patches, np.uint32), usage=self._wgpu.BufferUsage.STORAGE)
        self._group = None
        encoder = gpu.create_command_encoder()
        compute_pass = encoder.begin_compute_pass()
        self._dispatch(compute_pass, "recast_factors", len(patch_table) * len(patches))
        compute_pass.end()
        gpu.queue.submit([encoder.finish()])

    def _bind(self) -> Any:
        if self._group is None:
            resources = self._fixed[:2] + [self.radiosity, self.unshot] + self._fixed[4:] + [
                self.rays, self.blocked, self._patches, self._factors, self._factored,
                self._refined, self._deferred]
            self._group = self.device.device.create_bind_group(layout=self._layout, entries=[
                {"binding": k, "resource": {"buffer": b}} for k, b in enumerate(resources)])
        return self._group

    def _dispatch(self, compute_pass: Any, name: str, threads: int) -> None:
        compute_pass.set_pipeline(self._pipelines[name])
        compute_pass.set_bind_group(0, self._bind())
        compute_pass.set_bind_group(1, self._empty)
        compute_pass.set_bind_group(2, self._bvh_group)
        if name in ("select_shooters", "size_deferred"):
            compute_pass.dispatch_workgroups(1)
        elif name in INDIRECT:
            compute_pass.dispatch_workgroups_indirect(self._groups, 16 * INDIRECT.index(name))
        else:
            groups = max(1, math.ceil(threads / 64))
            compute_pass.dispatch_workgroups(min(groups, 65535), math.ceil(groups / 65535))

    def _read(self, source: Any, dtype: Any, size: int) -> np.ndarray:
        gpu = self.device.device
        readback = gpu.create_buffer(size=size, usage=self._wgpu.BufferUsage.MAP_READ
                                     | self._wgpu.BufferUsage.COPY_DST)
        encoder = gpu.create_command_encoder()
        encoder.copy_buffer_to_buffer(source, 0, readback, 0, size)
        gpu.queue.submit([encoder.finish()])
        readback.map_sync(self._wgpu.MapMode.READ)
        try:
            return np.frombuffer(readback.read_mapped(), dtype).copy()
        finally:
            readback.unmap()

    def blocked_rays(self, origins: np.ndarray, directions: np.ndarray,
                     reaches: np.ndarray) -> np.ndarray:
        """Whether something lies on each ray (unit directions) before its reach."""
        count = len(origins)
        if count == 0:
            return np.zeros(0, bool)
        rays = np.zeros((count, 2, 4), np.float32)
        rays[:, 0, :3], rays[:, 0, 3], rays[:, 1, :3] = origins, reaches, directions
        usage = self._wgpu.BufferUsage
        gpu = self.device.device
        self.rays = gpu.create_buffer_with_data(data=rays, usage=usage.STORAGE)
        self.blocked = gpu.create_buffer(size=4 * count, usage=usage.STORAGE | usage.COPY_SRC)
        self._group = None
        encoder = gpu.create_command_encoder()
        compute_pass = encoder.begin_compute_pass()
        self._dispatch(compute_pass, "visibility", count)
        compute_pass.end()
        gpu.queue.submit([encoder.finish()])
        return self._read(self.blocked, np.uint32, 4 * count) != 0

    def start(self, radiosity: np.ndarray) -> None:
        """Every element's radiosity, all of it unshot, and no shots yet."""
        self.device.device.queue.write_buffer(self.shots, 0, np.zeros(4, np.uint32))
        values = np.zeros((self.count, 4), np.float32)
        values[self.slots, :3] = radiosity
        self.device.device.queue.write_buffer(self.radiosity, 0, values)
        self.device.device.queue.write_buffer(self.unshot, 0, values)

    def shoot(self, passes: int, budget: int) -> int:
        """`passes` passes in one submit, `budget` shots at most; the shots taken so far."""
        gpu = self.device.device
        gpu.queue.write_buffer(self.shots, 8, np.array([budget], np.uint32))
        encoder = gpu.create_command_encoder()
        for _ in range(passes):
            compute_pass = encoder.begin_compute_pass()
            self._dispatch(compute_pass, "select_shooters", 1)
            compute_pass.end()
            # (a dispatch cannot read its size from a buffer it binds)
            encoder.copy_buffer_to_buffer(self.shots, 16, self._groups, 0, 12)
            compute_pass = encoder.begin_compute_pass()
            self._dispatch(compute_pass, "cast_factors", 0)
            self._dispatch(compute_pass, "size_deferred", 1)
            compute_pass.end()
            encoder.copy_buffer_to_buffer(self.shots, 32, self._groups, 16, 12)
            compute_pass = encoder.begin_compute_pass()
            self._dispatch(compute_pass, "trace_deferred", 0)
            self._dispatch(compute_pass, "shoot", len(self.elements.patch_areas))
            compute_pass.end()
        gpu.queue.submit([encoder.finish()])
        return int(self._read(self.shots, np.uint32, 16)[1])

    def unshot_energy(self) -> float:
        unshot = self._read(self.unshot, np.float32, 16 * self.count).reshape(-1, 4)[:, :3]
        return float((unshot.mean(axis=1) * self.areas).sum())

    def result(self) -> np.ndarray:
        values = self._read(self.radiosity, np.float32, 16 * self.count).reshape(-1, 4)
        return values[self.slots, :3].astype(np.float64)


def direct_light(scene: Scene, elements: Elements, solver: Solver) -> np.ndarray:
    """(E, 3): each element's direct diffuse light from the scene's lights, rho E cos / pi
    as the notes' model lights a surface of diffuse colour rho (Kd Cd max(N.L, 0) fatt Ip),
    with shadows cast through the elements (none for a light with `noshadow`)."""
    centres = elements.centres
    total = np.zeros((len(centres), 3))
    offset = solver.ray_offset
    for light in scene.lights:
        to_light, fatt = illumination.light_vector(centres, light)
        cosine = np.sum(elements.normals * to_light, axis=1)
        share = np.maximum(cosine, 0.0)[:, None] * fatt[..., None].reshape(-1, 1) \
            * np.asarray(light.colour) * elements.reflectance
        if light.spot_direction is not None:
            share *= illumination.spot_factor(to_light, light)[:, None]
        if light.shadows:
            lit = cosine > 0.0
            if light.position is None:
                reach = np.full(len(centres), 1e30)
            else:
                reach = np.linalg.norm(np.asarray(light.position) - centres, axis=1) - 2 * offset
            blocked = np.zeros(len(centres), bool)
            blocked[lit] = solver.blocked_rays(
                centres[lit] + elements.normals[lit] * offset, to_light[lit], reach[lit])
            share[blocked] = 0.0
        total += share
    return total


def solve(scene: Scene, size: float | None = None, residual: float = 1e-3,
          max_shots: int | None = None, device: Any = None,
          progress: Callable[[float, int], None] | None = None,
          elements_cut: int | None = None) -> Solution:
    """The scene's radiosity solution, to `residual` (unshot energy over what the emitters
    and the lights' first shot put in). Each patch is first cut into ELEMENT_LEVELS[0]^2
    elements; the first pass (the lights' direct light and the brightest patches' shots)
    shows where the solution bends, and the patches there are cut finer (refined), as Cohen,
    Greenberg, Immel and Brock (1986) cut elements after the first shots; then the solve.
    Interrupted (Ctrl-C), what it has so far. `elements_cut` (one of RADIOSITY_ELEMENT_CUTS)
    cuts every patch that many a side instead, none finer later."""
    check_radiosity(residual, elements_cut)
    size = patch_size(scene, size)
    elements = mesh_elements(scene, size, elements_cut)
    solver = Solver(elements, device)
    limit = max_shots if max_shots is not None else 20 * solver.count + 100
    direct = direct_light(scene, elements, solver)
    solver.start(elements.emission + direct)
    for _ in ELEMENT_LEVELS[1:] if elements_cut is None else ():
        solver.shoot(1, limit)
        finer = refined(elements, solver.result())
        if len(finer):
            levels = elements.levels.copy()
            levels[finer] *= 2
            elements = mesh_elements(scene, size, levels)
            solver.refine(elements, finer)
            direct = direct_light(scene, elements, solver)
        solver.start(elements.emission + direct)
    put_in = solver.unshot_energy()
    shots, left, interrupted = 0, 1.0, False
    try:
        while put_in > 0.0 and shots < limit:
            shots = solver.shoot(PASSES_PER_SUBMIT, limit - shots)
            left = solver.unshot_energy() / put_in
            if progress is not None:
                progress(left, shots)
            if left < residual:
                break
    except KeyboardInterrupt:
        interrupted = True
    if put_in <= 0.0:
        left = 0.0
    return Solution(elements, solver.result(), direct, left, shots, interrupted)


def terminal_progress(target: float) -> Callable[[float, int], None]:
    """A progress bar on stderr where it is a terminal (nothing elsewhere): the unshot
    energy's way down from 1 to `target`, on a log scale."""
    if not sys.stderr.isatty():
        return lambda left, shots: None
    started = time.perf_counter()

    def show(left: float, shots: int) -> None:
        done = min(max(math.log(max(left, 1e-30)) / math.log(target), 0.0), 1.0)
        bar = "#" * int(done * 30)
        sys.stderr.write(f"\rradiosity [{bar:30s}] {shots} shots, unshot {left:.2%} "
                         f"({time.perf_counter() - started:.1f} s)")
        if done >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def vertex_radiosity(mesh: Mesh, face_values: np.ndarray) -> np.ndarray:
    """(V, 3): each vertex's area-weighted mean of its faces' values (the notes' averaging
    of the faces round a vertex)."""
    areas = np.linalg.norm(face_cross_products(mesh.vertices, mesh.faces), axis=1) / 2.0
    sums = np.zeros((len(mesh.vertices), 3))
    weights = np.zeros(len(mesh.vertices))
    for corner in range(3):
        np.add.at(sums, mesh.faces[:, corner], face_values * areas[:, None])
        np.add.at(weights, mesh.faces[:, corner], areas)
    return sums / np.maximum(weights, 1e-300)[:, None]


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
