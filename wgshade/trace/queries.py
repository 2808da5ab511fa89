"""Rays cast on request (Renderer.cast_rays): each ray's nearest hit in the scene, or whether
anything lies on it before its reach, through the trace mode's hierarchies (ray_queries.wgsl)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from wgshade.gpu.bindings import group_entries
from wgshade.gpu.context import GpuContext
from wgshade.gpu.geometry import SceneGeometry
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Scene
from wgshade.trace.scene import trace_group

# Rays a workgroup (wgsl/trace/ray_queries.wgsl), and the most at once
QUERY_WORKGROUP = 64
MAX_QUERY_RAYS = 1 << 24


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


def cast_rays(context: GpuContext, geometry_of: Callable[[Scene], SceneGeometry],
              scene: Scene, origins: np.ndarray, directions: np.ndarray,
              reach: float | np.ndarray = math.inf, any_hit: bool = False) -> RayHits:
    """Renderer.cast_rays (which says what it answers): the rays checked, then cast in one
    dispatch on the scene's geometry from `geometry_of`, under the device's lock."""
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
    geometry = geometry_of(scene)
    rays = np.zeros((count, 2, 4), np.float32)
    rays[:, 0, :3] = origins - geometry.origin
    rays[:, 0, 3] = np.minimum(np.broadcast_to(reach, (count,)), 3e38)
    rays[:, 1, :3] = directions / lengths[:, None]
    if not count:
        return RayHits(np.zeros(0), np.zeros(0, np.int32), np.zeros(0, np.int32),
                       np.zeros(0, bool))
    usage = context.wgpu.BufferUsage
    with context.device.lock:
        traced = trace_group(context, geometry, scene.solids)
        gpu = context.device.device
        answers = gpu.create_buffer(size=16 * count, usage=usage.STORAGE | usage.COPY_SRC)
        readback = gpu.create_buffer(size=16 * count, usage=usage.MAP_READ | usage.COPY_DST)
        group = gpu.create_bind_group(layout=context.pipelines.query_layout,
                                      entries=group_entries("query", {
                                          "rays": {"buffer": context.upload(rays, usage.STORAGE)},
                                          "answers": {"buffer": answers}}))
        encoder = gpu.create_command_encoder()
        compute_pass = encoder.begin_compute_pass()
        compute_pass.set_pipeline(context.pipelines.ray_query(
            "any_hits" if any_hit else "nearest_hits", bool(scene.solids), traced.shape_kinds,
            traced.solid_arrays))
        compute_pass.set_bind_group(0, group)
        compute_pass.set_bind_group(1, context.empty_group)
        compute_pass.set_bind_group(2, traced.group)
        workgroups = -(-count // QUERY_WORKGROUP)
        compute_pass.dispatch_workgroups(min(workgroups, 65535), -(-workgroups // 65535))
        compute_pass.end()
        encoder.copy_buffer_to_buffer(answers, 0, readback, 0, 16 * count)
        context.device.queue.submit([encoder.finish()])
        readback.map_sync(context.wgpu.MapMode.READ)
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
                   np.where(hit, words[:, 1] - geometry.first_faces()[
                       np.where(hit, words[:, 2], 0)], -1).astype(np.int32), hit)
