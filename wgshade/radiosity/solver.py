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
from collections.abc import Callable
from typing import Any

import numpy as np

from wgshade.geometry.refine import barycentric_grid
from wgshade.gpu.bindings import group_entries, layout_entries
from wgshade.model import illumination
from wgshade.radiosity.elements import (
    ELEMENT_DTYPE,
    ELEMENT_LEVELS,
    ELEMENTS_PER_PATCH,
    FINEST_LEVEL,
    Elements,
    Solution,
    mesh_elements,
    patch_size,
    refined,
)
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Scene
from wgshade.scene.options import check_radiosity
from wgshade.trace import bvh
from wgshade.trace.offsets import RAY_OFFSET_SHARE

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
# Each patch's form factors to every element are kept (a patch shoots several times) where they
# take at most this much memory.
FACTOR_BYTES = 256 << 20
# Else each pass casts its shooters' factors again, into at most this much memory.
SCRATCH_BYTES = 256 << 20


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


# A pair of patches' rays meet only the groups of occluders that may lie between them (a
# bit each: at most 32 groups, in a spatial order).
OCCLUDER_GROUPS = 32


def _occluder_groups(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """The occluders (T, 3, 3) for radiosity.wgsl: each triangle's corners (3 T, 4), ordered so that each group of `size` consecutive ones lies close
    together (split in halves across the widest side of their centroids' bounds); each group's
    bounds and, for groups of one, its plane (3 G, 4); and `size`. (One unused row each where
    there are none.)"""
    size = max(1, -(-len(triangles) // OCCLUDER_GROUPS))
    order = _spatial_order(triangles.mean(axis=1), np.arange(len(triangles)), size)
    triangles = triangles[order]
    rows = np.zeros((max(len(triangles), 1), 3, 4), np.float32)
    rows[:len(triangles), :, :3] = triangles
    count = -(-len(triangles) // size)
    groups = np.zeros((max(count, 1), 3, 4), np.float32)
    for group in range(count):
        members = triangles[group * size:(group + 1) * size].reshape(-1, 3)
        groups[group, 0, :3], groups[group, 1, :3] = members.min(axis=0), members.max(axis=0)
    if size == 1 and count:
        normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        normals /= np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]
        groups[:, 2, :3] = normals
        groups[:, 2, 3] = np.einsum("tc,tc->t", normals, triangles[:, 0])
    return rows.reshape(-1, 4), groups.reshape(-1, 4), size


def _spatial_order(points: np.ndarray, indices: np.ndarray, size: int) -> np.ndarray:
    """`indices` ordered so that runs of `size` lie together: halved across the widest side
    of their points' bounds, the halves in turn, down to `size`."""
    if len(indices) <= size:
        return indices
    chosen = points[indices]
    axis = int(np.argmax(np.ptp(chosen, axis=0)))
    ordered = indices[np.argsort(chosen[:, axis], kind="stable")]
    half = -(-len(ordered) // (2 * size)) * size    # (whole groups in the first half)
    return np.concatenate([_spatial_order(points, ordered[:half], size),
                           _spatial_order(points, ordered[half:], size)])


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
        self.samples = _sample_weights(SAMPLE_LEVEL)
        occluders, groups, group_size = _occluder_groups(elements.occluders)
        solve = np.array([count, len(self.samples), len(elements.occluders), patches,
                          group_size, -(-len(elements.occluders) // group_size), 0, 0], np.uint32)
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
        self._solve, self._elements = buffer(solve, usage.UNIFORM), buffer(table)
        self._sample_weights = buffer(self.samples)
        self._patches = buffer(patch_table)
        self._occluders, self._occluder_groups = buffer(occluders), buffer(groups)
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
        self._layout = gpu.create_bind_group_layout(entries=layout_entries("radiosity"))
        walked = ("nodes", "triangles")   # (of the trace group's bindings)
        bvh_layout = gpu.create_bind_group_layout(entries=layout_entries("trace", walked))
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
        self._bvh_group = gpu.create_bind_group(layout=bvh_layout, entries=group_entries(
            "trace", {name: {"buffer": buffer(data)}
                      for name, data in zip(walked, (hierarchy.nodes, hierarchy.triangles))}))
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
        gpu.queue.write_buffer(self._elements, 0, table)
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
            buffers = {"solve": self._solve, "elements": self._elements,
                       "radiosity": self.radiosity, "unshot": self.unshot, "shots": self.shots,
                       "sample_weights": self._sample_weights, "rays": self.rays,
                       "blocked": self.blocked, "patches": self._patches,
                       "factors": self._factors, "factored": self._factored,
                       "refined": self._refined, "deferred": self._deferred,
                       "occluders": self._occluders, "occluder_groups": self._occluder_groups}
            self._group = self.device.device.create_bind_group(
                layout=self._layout, entries=group_entries(
                    "radiosity", {name: {"buffer": b} for name, b in buffers.items()}))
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


def ray_offsets(points: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """How far off each point (N, 3) a visibility ray starts: a share of the point's own
    magnitude and of the side of the surface it stands for (`sizes`), as radiosity.wgsl's
    offset_at, never of the scene's extent."""
    return RAY_OFFSET_SHARE * (np.abs(points).max(axis=1) + sizes)


def direct_light(scene: Scene, elements: Elements, solver: Solver) -> np.ndarray:
    """(E, 3): each element's direct diffuse light from the scene's lights, rho E cos / pi
    as the notes' model lights a surface of diffuse colour rho (Kd Cd max(N.L, 0) fatt Ip),
    with shadows cast through the elements (none for a light with `noshadow`)."""
    centres = elements.centres
    total = np.zeros((len(centres), 3))
    offset = ray_offsets(centres, np.sqrt(elements.areas))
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
                centres[lit] + elements.normals[lit] * offset[lit, None], to_light[lit],
                reach[lit])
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
