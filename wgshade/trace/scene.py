"""The scene as the trace mode's rays see it: the hierarchies over its triangles and exact
shapes, its CSG solids' programs (wgsl/trace/solids.wgsl), and the bind group of both (group 2 of the traced output
pass and of ray queries)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from wgshade.geometry.mesh import vertex_normals
from wgshade.gpu.bindings import group_entries
from wgshade.gpu.context import GpuContext
from wgshade.gpu.geometry import SceneGeometry
from wgshade.scene.objects import Csg, Mesh, Scene
from wgshade.scene.shapes import SHAPE_KINDS, Shape
from wgshade.trace import bvh


def side_of_winding(mesh: Mesh) -> np.ndarray:
    """1 for each face whose winding's normal points the way its corners' normals do, else
    -1."""
    corners = mesh.vertices[mesh.faces]
    winding = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    along = np.sum(winding * vertex_normals(mesh)[mesh.faces].sum(axis=1), axis=-1)
    return np.where(along >= 0.0, 1.0, -1.0).astype(np.float32)


# The parent of a solid's root operation.
NO_PARENT = 0xFFFF
# The most a union's count can reach (a point is in it from a count of 1).
UNBOUNDED = 0xFFFF


def solid_program(solid: Csg) -> tuple[np.ndarray, np.ndarray]:
    """The solid as solids.wgsl walks it, its nested operations of one kind merged: a word for
    each leaf (its operation, | its weight << 16), and two for each operation, numbered from
    the root down (its parent and weight, as a leaf's; the range low | high << 16 of its count
    within which it holds a point). An operation counts the weights of its operands that hold
    the point: 1 each, but 2 for a difference's subtracted ones, so that a union holds a point
    from a count of 1, an intersection at the count of its operands, a difference at 1."""
    leaves: list[int] = []
    operations: list[tuple[int, int]] = []

    def place(csg: Csg, parent: int, weight: int) -> None:
        number = len(operations)
        count = len(csg.operands)
        low, high = {"union": (1, UNBOUNDED), "intersect": (count, count),
                     "difference": (1, 1)}[csg.operation]
        operations.append((parent | weight << 16, low | high << 16))
        for position, operand in enumerate(csg.operands):
            weight = 2 if csg.operation == "difference" and position > 0 else 1
            if isinstance(operand, Csg):
                place(operand, number, weight)
            else:
                leaves.append(number | weight << 16)

    place(solid.merged(), NO_PARENT, 0)
    return np.array(leaves, np.uint32), np.array(operations, np.uint32).reshape(-1)


def solid_tables(solids: Sequence[Csg], object_count: int, boxes: list[np.ndarray]
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The `solids` entries (first tree, operand count, first word of its tables, operation
    count) and the `tables` words: a bit for each object, set where it is in a solid; then
    each solid's box (its low and high corners, `boxes`, as float32 bits), the tree over its
    operands' boxes (bvh.build_forest's), its leaves' words and its operations'
    (solid_program)."""
    words = [np.zeros(max(1, -(-object_count // 32)), np.uint32)]
    for index in (index for solid in solids for index in solid.objects()):
        words[0][index // 32] |= np.uint32(1 << index % 32)
    entries = []
    first_tree, first_word = 1, len(words[0])
    operand_tree = 1 + sum(len(solid.leaves()) for solid in solids)
    for number, (solid, box) in enumerate(zip(solids, boxes)):
        leaves, operations = solid_program(solid)
        words += [np.asarray(box, np.float32).reshape(6).view(np.uint32),
                  np.array([operand_tree + number], np.uint32), leaves, operations]
        entries.append([first_tree, len(leaves), first_word, len(operations) // 2])
        first_tree += len(leaves)
        first_word += 7 + len(leaves) + len(operations)
    return np.array(entries or [[0, 0, 0, 0]], np.uint32), np.concatenate(words)


def exact_shape(mesh: Mesh) -> Shape | None:
    """The shape the trace mode's rays meet in place of the mesh's triangles: its own, where
    nothing it carries (vertex colours, texture coordinates) needs the triangles."""
    if mesh.colours is not None or mesh.uvs is not None or mesh.face_colours is not None:
        return None
    return mesh.shape


def triangles_mapped_uv(scene: Scene) -> bool:
    """Whether a texture maps uv on a mesh's triangles, whose (u, v) only the trace mode's
    hits carry (its eye's rays are cast for them)."""
    return any(texture.mapping is not None and texture.mapping.kind == "uv"
               and exact_shape(obj.mesh) is None
               for obj in scene.objects for texture in obj.material.textures)


def shape_table(shapes: Sequence[Shape], origin: np.ndarray) -> np.ndarray:
    """(vec4 count, 4) float32 for shapes.wgsl: each shape's transform from the device's
    coordinates (the world's less `origin`) into its own, three rows, then its kind, its
    parameter and (a poly) where its outline begins; then the polys' outlines, two corners a
    vec4."""
    outlines = [shape.outline for shape in shapes if shape.outline is not None]
    rows = 4 * max(len(shapes), 1) + sum(-(-len(outline) // 2) for outline in outlines)
    table = np.zeros((rows, 4), np.float32)
    at = 4 * max(len(shapes), 1)
    for index, shape in enumerate(shapes):
        to_shape = shape.to_shape()
        to_shape[:3, 3] += to_shape[:3, :3] @ origin
        table[4 * index:4 * index + 3] = to_shape[:3]
        table[4 * index + 3, :3] = SHAPE_KINDS.index(shape.kind), shape.parameter, at
        if shape.outline is not None:
            corners = np.zeros((-(-len(shape.outline) // 2) * 2, 2))
            corners[:len(shape.outline)] = shape.outline
            table[at:at + len(corners) // 2] = corners.reshape(-1, 4)
            at += len(corners) // 2
    return table


# The most operands of a solid whose next hits a ray keeps at once (more wait: solids.wgsl).
MAX_MET_OPERANDS = 16


def solid_arrays(solids: Sequence[Csg]) -> tuple[int, int]:
    """The sizes of solids.wgsl's arrays for the solids: their most operations, and the most
    operands a ray keeps (at most MAX_MET_OPERANDS), each rounded up to a power of two (so that
    few variants of the shader are compiled)."""
    programs = [solid_program(solid) for solid in solids]
    operations = max((len(program[1]) // 2 for program in programs), default=1)
    operands = min(max((len(program[0]) for program in programs), default=1), MAX_MET_OPERANDS)
    return 1 << (operations - 1).bit_length(), 1 << (operands - 1).bit_length()


@dataclass(frozen=True)
class TracedScene:
    solids: tuple[Csg, ...]
    group: Any      # the trace group
    shape_kinds: int   # which kinds of exact shape rays meet (shapes.wgsl's SHAPE_KINDS)
    solid_arrays: tuple[int, int] = (1, 1)   # (solid_arrays)


def trace_group(context: GpuContext, geometry: SceneGeometry,
                solids: Sequence[Csg]) -> TracedScene:
    """The hierarchies over the scene's triangles and exact shapes, in the device's
    coordinates (relative to the scene's origin): one over the objects outside CSG solids,
    one for each operand of a solid (its objects); built once per geometry and solids (kept
    on the geometry)."""
    key = tuple(solids)
    if geometry.trace_group is None or geometry.trace_group.solids != key:
        operands = [leaf for solid in solids for leaf in solid.leaves()]
        in_solids = {index for leaf in operands for index in leaf}
        first_faces = np.cumsum([0] + [draw.face_count for draw in geometry.draws])
        corners, objects, sides, faces, shape_of, loose = [], [], [], [], [], []
        shapes: list[Shape] = []
        for mesh, draw, first in zip(geometry.meshes, geometry.draws, first_faces):
            shape = exact_shape(mesh)
            if shape is not None:
                low, high = shape.bounds()
                corners.append(bvh.shape_stand_ins(low[None] - geometry.origin,
                                                   high[None] - geometry.origin))
                count, faces_here, shape_of_here = 1, [first], [len(shapes)]
                shapes.append(shape)
                sides.append(np.ones(1, np.float32))
                # (a plane outside solids is met by every ray before the tree, as Rayshade
                # meets its unbounded objects: in the tree its box would widen every box
                # above it, and the siblings' boxes quantised in those frames)
                loose.append([shape.kind == "plane" and draw.object_index not in in_solids])
            else:
                corners.append(mesh.vertices[mesh.faces] - geometry.origin)
                count = draw.face_count
                faces_here = np.arange(first, first + count)
                shape_of_here = np.full(count, -1)
                # Which side of each triangle of a solid's object is out: its winding's
                # normal against its corners' normals (a ray's way in or out is told by it,
                # not by the interpolated normal, which near a silhouette can face both ways)
                sides.append(side_of_winding(mesh) if draw.object_index in in_solids
                             else np.ones(count, np.float32))
                loose.append(np.zeros(count, bool))
            objects.append(np.full(count, draw.object_index))
            faces.append(faces_here)
            shape_of.append(shape_of_here)

        def joined(parts: list, empty: np.ndarray) -> np.ndarray:
            return np.concatenate(parts) if parts else empty

        triangles = joined(corners, np.zeros((0, 3, 3))).astype(np.float32)
        owners = joined(objects, np.zeros(0, np.int64))
        forest = bvh.build_forest(triangles, owners, operands,
                                  joined(sides, np.zeros(0, np.float32)),
                                  joined(faces, np.zeros(0, np.int64)),
                                  joined(shape_of, np.zeros(0, np.int64)),
                                  joined(loose, np.zeros(0, bool)),
                                  tuple(len(solid.leaves()) for solid in solids))
        # each solid's box: about its triangles and its shapes' stand-ins
        mine = [triangles[np.isin(owners, solid.objects())].reshape(-1, 3) for solid in solids]
        boxes = [np.concatenate([points.min(axis=0), points.max(axis=0)]) if len(points)
                 else np.zeros(6) for points in mine]
        solid_entries, tables = solid_tables(
            solids, max((draw.object_index + 1 for draw in geometry.draws), default=0), boxes)
        usage = context.wgpu.BufferUsage.STORAGE
        hierarchy = forest.hierarchy
        buffers = {"nodes": context.upload(hierarchy.nodes, usage),
                   "triangles": context.upload(hierarchy.triangles, usage),
                   "slot_faces": context.upload(hierarchy.slot_faces, usage),
                   "normals": geometry.normals(context), "indices": geometry.indices,
                   "colours": geometry.colours, "uvs": geometry.uvs, "trees": context.upload(forest.trees, usage),
                   "solids": context.upload(solid_entries, usage),
                   "tables": context.upload(tables, usage),
                   "shapes": context.upload(shape_table(shapes, geometry.origin), usage)}
        geometry.trace_group = TracedScene(key, context.device.device.create_bind_group(
            layout=context.pipelines.trace_layout,
            entries=group_entries("trace", {name: {"buffer": buffer}
                                            for name, buffer in buffers.items()})),
            sum(1 << kind for kind in {SHAPE_KINDS.index(shape.kind) for shape in shapes}),
            solid_arrays(solids))
    return geometry.trace_group
