"""Radiosity: the notes' colour bleeding, the diffuse interreflection that the ambient term
stands in for, solved on the device.

Each object's faces are cut into patches of about the patch size (the same cut for every
face of an object, so that neighbours share their edges' vertices: no T-junctions), each
patch into 4 x 4 elements. Every element obeys L_i = emit_i + rho_i sum_j F_ij L_j
(radiances in pixel units, per channel; rho the surface's diffuse colour). The point and
spot lights and the lights at infinity are the first shot: their direct diffuse light at
each element's centre, with shadows. Then progressive refinement (Cohen, Chen, Wallace and
Greenberg 1988) shoots the patches with the most unshot energy to every element, those
within SHOOT_SHARE of the most in one pass, with form factors cast as rays (Wallace,
Elmquist and Haines 1989) through a bounding volume hierarchy of the scene's triangles that
can block a ray, until the unshot energy is under `residual` of what the emitters and
lights put in (wgsl/radiosity.wgsl).

The solution is shown through the meshes' vertex colours: radiosity_scene() gives each
object its elements' mesh, each vertex the area-weighted mean of the elements round it
(each element its own in flat shading), and the illumination model takes that colour as the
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

from wgshade import bvh, illumination
from wgshade.geometry import face_cross_products
from wgshade.refine import barycentric_grid, subdivided
from wgshade.scene import InputError, Mesh, Object, Scene, SceneWarning

# The default patch size: this share of the scene's diagonal.
DEFAULT_PATCH_SHARE = 1.0 / 12.0
# Each patch is cut into this many elements a side (a multiple of 4: a patch's elements'
# factors are whole vec4us of 16-bit floats): patches shoot, elements receive. Shooters, not receivers, set the cost: 4 x 4
# elements of 120 mm patches (the Cornell box's 10,784) take a quarter of the form factors
# and shots of 2 x 2 elements of 60 mm patches, elements of the same size.
ELEMENT_LEVEL = 4
ELEMENTS_PER_PATCH = ELEMENT_LEVEL ** 2
MAX_LEVEL = 64                    # segments an edge at most, per object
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
    patch's ELEMENTS_PER_PATCH elements consecutive."""

    patch_corners: np.ndarray  # (P, 3, 3)
    patch_normals: np.ndarray  # (P, 3) unit
    patch_areas: np.ndarray    # (P,)
    corners: np.ndarray        # (E, 3, 3)
    normals: np.ndarray        # (E, 3) unit
    areas: np.ndarray          # (E,)
    reflectance: np.ndarray    # (E, 3) rho
    emission: np.ndarray       # (E, 3)
    meshes: list[Mesh]         # each object's elements as a mesh, its faces in element order
    starts: np.ndarray         # (objects + 1,) each object's first element
    # (T, 3, 3) those of the scene's own triangles, uncut, that can block a visibility ray:
    # the elements lie on them, so they block the same rays as the elements would
    occluders: np.ndarray

    @property
    def centres(self) -> np.ndarray:
        return self.corners.mean(axis=1)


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


def mesh_elements(scene: Scene, size: float) -> Elements:
    """Each object cut into patches no longer a side than `size` (within MAX_LEVEL), each
    patch into ELEMENTS_PER_PATCH elements."""
    meshes, patches, starts = [], [], [0]
    for obj in scene.objects:
        edges = np.diff(obj.mesh.vertices[obj.mesh.faces][:, [0, 1, 2, 0]], axis=1)
        longest = float(np.linalg.norm(edges, axis=-1).max()) if len(obj.mesh.faces) else 0.0
        level = int(min(max(math.ceil(longest / size), 1), MAX_LEVEL))
        patches.append(subdivided(obj.mesh, level))
        meshes.append(subdivided(patches[-1], ELEMENT_LEVEL))
        starts.append(starts[-1] + len(meshes[-1].faces))
    patch_corners, patch_normals, patch_areas = _frames(patches)
    corners, normals, areas = _frames(meshes)
    counts = np.diff(starts)
    per_object = [(obj.material.diffuse, obj.material.emit) for obj in scene.objects]
    return Elements(patch_corners=patch_corners, patch_normals=patch_normals,
                    patch_areas=patch_areas, corners=corners, normals=normals, areas=areas,
                    reflectance=np.repeat([rho for rho, _ in per_object], counts, axis=0)
                    .reshape(-1, 3),
                    emission=np.repeat([emit for _, emit in per_object], counts, axis=0)
                    .reshape(-1, 3),
                    meshes=meshes, starts=np.array(starts),
                    occluders=occluders(scene))


def occluders(scene: Scene) -> np.ndarray:
    """(T, 3, 3): the scene's triangles that can lie across a ray between two of its points
    or from one to a light. A triangle with all of them on one side of its plane cannot
    (the ray stays on that side), as a room's walls block nothing inside the room; rays
    through a tree of the rest (in the Cornell box, the blocks and the lamp: 22 triangles of
    32) cost a fraction. Points within rounding (PLANE_TOLERANCE of the scene's size) of the
    plane count as on it."""
    triangles = _frames([obj.mesh for obj in scene.objects])[0]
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
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1), 1e-300)[:, None]
    tolerance = PLANE_TOLERANCE * size
    blocks = np.zeros(len(triangles), bool)
    for start in range(0, len(triangles), 256):
        chunk = slice(start, start + 256)
        heights = np.einsum("tpc,tc->tp", points[None] - triangles[chunk, None, 0],
                            normals[chunk])
        blocks[chunk] = (heights.min(axis=1) < -tolerance) & (heights.max(axis=1) > tolerance)
    return triangles[blocks]


def _sample_weights(level: int) -> np.ndarray:
    """Barycentric weights (level^2, 4) of the centroids of a triangle cut level x level."""
    weights, triangles = barycentric_grid(level)
    centroids = weights[triangles].mean(axis=1)
    return np.concatenate([centroids, np.zeros((len(centroids), 1))], axis=1).astype(np.float32)


class Solver:
    """The device's side of a solve: the elements, their hierarchy, and the passes."""

    def __init__(self, elements: Elements, device: Any = None) -> None:
        import wgpu

        from wgshade.gpu import get_device
        from wgshade.pipelines import compose

        self._wgpu = wgpu
        self.elements = elements
        self.device = device or get_device()
        gpu = self.device.device
        count = len(elements.areas)
        if count == 0:
            raise InputError("radiosity needs a scene with surfaces")
        table = np.zeros(count, ELEMENT_DTYPE)
        table["a"][:, :3], table["b"][:, :3], table["c"][:, :3] = (
            elements.corners[:, k] for k in range(3))
        table["a"][:, 3] = elements.areas
        table["centre"][:, :3] = elements.centres
        table["normal"][:, :3] = elements.normals
        table["reflectance"][:, :3] = elements.reflectance
        # how far off a surface its visibility rays start, direct light's and the shots'
        self.ray_offset = RAY_OFFSET * float(np.ptp(elements.corners.reshape(-1, 3),
                                                    axis=0).max())
        self.samples = _sample_weights(SAMPLE_LEVEL)
        patch_table = np.zeros((len(elements.patch_corners), 4, 4), np.float32)
        patch_table[:, :3, :3] = elements.patch_corners
        patch_table[:, 0, 3] = elements.patch_areas
        patch_table[:, 3, :3] = elements.patch_normals
        solve = np.array([count, len(self.samples), 0, len(patch_table)], np.uint32)
        solve[2] = np.float32(self.ray_offset).view(np.uint32)
        hierarchy = bvh.build(elements.occluders.astype(np.float32))
        usage = wgpu.BufferUsage
        storage = usage.STORAGE | usage.COPY_DST | usage.COPY_SRC

        def buffer(data: np.ndarray, kind: int = storage) -> Any:
            return gpu.create_buffer_with_data(data=np.ascontiguousarray(data), usage=kind)

        self.count = count
        self.radiosity = buffer(np.zeros((count, 4), np.float32))
        self.unshot = buffer(np.zeros((count, 4), np.float32))
        self.shots = buffer(np.zeros(8 + 6 * MAX_SHOOTERS, np.uint32))
        self._factor_groups = gpu.create_buffer(size=12, usage=usage.INDIRECT | usage.COPY_DST)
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
        code = compose(("bvh", "radiosity"), {"LEAF_SIZE": str(bvh.LEAF_SIZE),
                                             "ELEMENTS_PER_PATCH": str(ELEMENTS_PER_PATCH),
                                             "MAX_SHOOTERS": str(MAX_SHOOTERS),
                                             "SHOOT_SHARE": repr(float(SHOOT_SHARE))})
        module = gpu.create_shader_module(label="wgshade radiosity", code=code)
        compute = wgpu.ShaderStage.COMPUTE
        kinds = ["uniform", "read-only-storage", "storage", "storage", "storage",
                 "read-only-storage", "read-only-storage", "storage", "read-only-storage",
                 "storage", "storage"]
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
        self._pipelines = {name: gpu.create_compute_pipeline(
            layout=pipeline_layout, compute={
                "module": module, "entry_point": name,
                "constants": {"KEEP_FACTORS": 1 if self.keep_factors else 0,
                              "FACTOR_ROWS": rows}})
            for name in ("select_shooters", "cast_factors", "shoot", "visibility")}
        self._bvh_group = gpu.create_bind_group(layout=bvh_layout, entries=[
            {"binding": k, "resource": {"buffer": buffer(data)}}
            for k, data in enumerate((hierarchy.nodes, hierarchy.triangles))])
        self._group: Any = None

    def _bind(self) -> Any:
        if self._group is None:
            resources = self._fixed[:2] + [self.radiosity, self.unshot] + self._fixed[4:] + [
                self.rays, self.blocked, self._patches, self._factors, self._factored]
            self._group = self.device.device.create_bind_group(layout=self._layout, entries=[
                {"binding": k, "resource": {"buffer": b}} for k, b in enumerate(resources)])
        return self._group

    def _dispatch(self, compute_pass: Any, name: str, threads: int) -> None:
        compute_pass.set_pipeline(self._pipelines[name])
        compute_pass.set_bind_group(0, self._bind())
        compute_pass.set_bind_group(1, self._empty)
        compute_pass.set_bind_group(2, self._bvh_group)
        if name == "select_shooters":
            compute_pass.dispatch_workgroups(1)
        elif name == "cast_factors":
            compute_pass.dispatch_workgroups_indirect(self._factor_groups, 0)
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
        """Every element's radiosity, all of it unshot."""
        values = np.zeros((self.count, 4), np.float32)
        values[:, :3] = radiosity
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
            encoder.copy_buffer_to_buffer(self.shots, 16, self._factor_groups, 0, 12)
            compute_pass = encoder.begin_compute_pass()
            self._dispatch(compute_pass, "cast_factors", 0)
            self._dispatch(compute_pass, "shoot", len(self.elements.patch_areas))
            compute_pass.end()
        gpu.queue.submit([encoder.finish()])
        return int(self._read(self.shots, np.uint32, 16)[1])

    def unshot_energy(self) -> float:
        unshot = self._read(self.unshot, np.float32, 16 * self.count).reshape(-1, 4)[:, :3]
        return float((unshot.mean(axis=1) * self.elements.areas).sum())

    def result(self) -> np.ndarray:
        return self._read(self.radiosity, np.float32, 16 * self.count).reshape(-1, 4)[:, :3] \
            .astype(np.float64)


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
          progress: Callable[[float, int], None] | None = None) -> Solution:
    """The scene's radiosity solution, to `residual` (unshot energy over what the emitters
    and the lights' first shot put in). Interrupted (Ctrl-C), what it has so far."""
    if not (math.isfinite(residual) and 0.0 < residual < 1.0):
        raise InputError(f"radiosity residual must be between 0 and 1, got {residual!r}")
    elements = mesh_elements(scene, patch_size(scene, size))
    solver = Solver(elements, device)
    direct = direct_light(scene, elements, solver)
    solver.start(elements.emission + direct)
    put_in = solver.unshot_energy()
    shots, left, interrupted = 0, 1.0, False
    limit = max_shots if max_shots is not None else 20 * solver.count + 100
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


def vertex_radiosity(mesh: Mesh, element_values: np.ndarray) -> np.ndarray:
    """(V, 3): each vertex's area-weighted mean of its elements' values (the notes'
    averaging of the faces round a vertex)."""
    areas = np.linalg.norm(face_cross_products(mesh.vertices, mesh.faces), axis=1) / 2.0
    sums = np.zeros((len(mesh.vertices), 3))
    weights = np.zeros(len(mesh.vertices))
    for corner in range(3):
        np.add.at(sums, mesh.faces[:, corner], element_values * areas[:, None])
        np.add.at(weights, mesh.faces[:, corner], areas)
    return sums / np.maximum(weights, 1e-300)[:, None]


def _shown_meshes(solution: Solution, kind: str) -> list[tuple[Mesh, float]]:
    """Each object's elements' mesh coloured with the radiosity (per vertex, or in "flat"
    per element, on vertices of its own; in "trace" less the lights' direct light, which
    the trace mode adds with exact shadows), the colours divided by their scale (at least 1)
    to run 0..1."""
    if kind not in solution.shown:
        elements, shown = solution.elements, []
        shown_values = solution.radiosity - (solution.direct if kind == "trace" else 0.0)
        for index, mesh in enumerate(elements.meshes):
            values = shown_values[elements.starts[index]:elements.starts[index + 1]]
            if kind == "flat":
                corners = mesh.faces.reshape(-1)
                mesh = Mesh(mesh.vertices[corners], np.arange(len(corners)).reshape(-1, 3),
                            mesh.normals[corners] if mesh.normals is not None else None,
                            mesh.name)
                colours = np.repeat(values, 3, axis=0)
            else:
                mesh = replace(mesh)
                colours = vertex_radiosity(mesh, values)
            scale = max(float(colours.max()), 1.0)
            mesh.colours = (colours / scale).astype(np.float32)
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
    kind = mode if mode in ("flat", "trace") else "smooth"
    objects = []
    for obj, (mesh, scale) in zip(scene.objects, _shown_meshes(solution, kind)):
        with warnings.catch_warnings():   # an ambient "colour" above 1: a scale, here
            warnings.simplefilter("ignore", SceneWarning)
            material = replace(obj.material, ambient=(scale, scale, scale), texture=None,
                               diffuse=obj.material.diffuse if kind == "trace"
                               else (0.0, 0.0, 0.0))
        objects.append(Object(mesh, material, cull=obj.cull))
    return replace(scene, objects=objects)
