"""The scene as the trace mode's rays see it: the hierarchies over its triangles, its CSG solids'
truth tables, and the bind group of both (group 2 of the traced output pass and of ray
queries)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from wgshade.geometry.mesh import vertex_normals
from wgshade.gpu.bindings import group_entries
from wgshade.gpu.context import GpuContext
from wgshade.gpu.geometry import SceneGeometry
from wgshade.scene.objects import Csg, Mesh
from wgshade.trace import bvh


def side_of_winding(mesh: Mesh) -> np.ndarray:
    """1 for each face whose winding's normal points the way its corners' normals do, else
    -1."""
    corners = mesh.vertices[mesh.faces]
    winding = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    along = np.sum(winding * vertex_normals(mesh)[mesh.faces].sum(axis=1), axis=-1)
    return np.where(along >= 0.0, 1.0, -1.0).astype(np.float32)


def trace_group(context: GpuContext, geometry: SceneGeometry, solids: Sequence[Csg]) -> Any:
    """The hierarchies over the scene's triangles, in the device's coordinates (relative to
    the scene's origin): one over the objects outside CSG solids, one for each object in one;
    built once per geometry and solids (kept on the geometry)."""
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
        usage = context.wgpu.BufferUsage.STORAGE
        hierarchy = forest.hierarchy
        buffers = {"nodes": context.upload(hierarchy.nodes, usage),
                   "triangles": context.upload(hierarchy.triangles, usage),
                   "slot_faces": context.upload(hierarchy.slot_faces, usage),
                   "normals": geometry.normals(context), "indices": geometry.indices,
                   "colours": geometry.colours, "trees": context.upload(forest.trees, usage),
                   "solids": context.upload(solid_entries, usage),
                   "tables": context.upload(np.concatenate(tables) if tables
                                            else np.zeros(1, np.uint32), usage)}
        geometry.trace_group = (key, context.device.device.create_bind_group(
            layout=context.pipelines.trace_layout,
            entries=group_entries("trace", {name: {"buffer": buffer}
                                            for name, buffer in buffers.items()})))
    return geometry.trace_group[1]
