"""A scene's meshes on the device: uploaded once, relative to a nearby origin, with the buffers
each way of drawing them needs made on first use."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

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
from wgshade.gpu.bindings import group_entries
from wgshade.scene.camera import Camera
from wgshade.scene.errors import SceneWarning
from wgshade.scene.objects import Mesh, Scene

if TYPE_CHECKING:
    from wgshade.gpu.context import GpuContext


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


def relative_positions(meshes: Sequence[Mesh], origin: np.ndarray) -> np.ndarray:
    """The meshes' vertices, one after another, relative to `origin`, as the device keeps
    them (float32, small near the geometry)."""
    return (np.concatenate([mesh.vertices for mesh in meshes]) - origin).astype(np.float32)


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
    _normals: Any = None
    # normals and face polygons, for screen-space (False) and scan-line (True) interpolation
    _polygon_groups: dict[bool, Any] = field(default_factory=dict)
    # flat mode's positions, face data, indices, colours and texture coordinates
    _flat: tuple[Any, Any, Any, Any, Any] | None = None
    # deferred Phong's, with object and face outputs: the normals and faces of flat mode's
    # vertices (each face's first corner copied, its provoking vertex)
    _provoking: tuple[Any, Any] | None = None
    # the trace mode's solids and bind group of its hierarchies (built on first use)
    trace_group: Any = None   # the trace mode's TracedScene (wgshade.trace.scene), made once
    # by the count of lights: the groups of lights the trace mode lights a pass each, where
    # one pass with all of them ran past llvmpipe's loop limit (trace.wgsl)
    light_groups: dict[int, int] = field(default_factory=dict)
    loop_limit_warned: bool = False
    # the wire frame's: each mesh's edges, the bands' buffer and the bind group
    _wire: tuple[list[WireEdges], Any, Any] | None = None
    # its faces' corners, each a vertex of its own: positions, and corner and drawn edges
    wire_corners: tuple[Any, Any] | None = None
    # the viewer the bands in the wire frame's buffer were chosen for, and where each draw's
    # bands start there: a frame from the same viewer reuses them
    _wire_bands: tuple[tuple[float, ...], list[int]] | None = None

    @classmethod
    def upload(cls, context: GpuContext, scene: Scene) -> SceneGeometry:
        meshes = tuple(obj.mesh for obj in scene.objects)
        usage = context.wgpu.BufferUsage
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
                                  SceneWarning, stacklevel=5)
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
        return cls(
            meshes=meshes,
            origin=origin,
            positions=context.upload(positions, usage.VERTEX | usage.STORAGE),
            indices=context.upload(index_data, usage.INDEX | usage.STORAGE),
            draws=draws,
            colours=context.upload(colours, usage.STORAGE),
            coloured=coloured,
            uvs=context.upload(texture_coordinates(meshes, [None] * len(meshes)), usage.STORAGE),
        )

    def vertex_offsets(self) -> np.ndarray:
        return np.cumsum([0] + [len(mesh.vertices) for mesh in self.meshes[:-1]])

    def first_faces(self) -> np.ndarray:
        """Each object's first face among the scene's faces, by the object's index."""
        first = np.zeros(max([draw.object_index for draw in self.draws], default=0) + 1,
                         np.int64)
        for draw in self.draws:
            first[draw.object_index] = draw.first_face
        return first

    def normals(self, context: GpuContext) -> Any:
        if self._normals is None:
            normals = np.concatenate([vertex_normals(mesh) for mesh in self.meshes]) \
                if self.meshes else np.zeros((1, 3), np.float32)
            usage = context.wgpu.BufferUsage
            self._normals = context.upload(normals.astype(np.float32),
                                           usage.VERTEX | usage.STORAGE)
        return self._normals

    def flat_buffers(self, context: GpuContext) -> tuple[Any, Any, Any, Any, Any]:
        """Flat mode's positions, face data, indices, colours and texture coordinates: each
        face has a vertex of its own as its first corner, which carries the face's data."""
        if self._flat is None:
            usage = context.wgpu.BufferUsage
            positions, data, faces = [], [], []
            count = 0
            for mesh in self.meshes:
                mesh_positions, mesh_data, mesh_faces = flat_shading_vertices(mesh, self.origin)
                positions.append(mesh_positions)
                data.append(mesh_data)
                faces.append(mesh_faces + np.uint32(count))
                count += len(mesh_positions)
            if not self.meshes:
                positions, data, faces = [np.zeros((1, 3), np.float32)], \
                    [np.zeros((1, 6), np.float32)], [np.zeros((1, 3), np.uint32)]
            colours = self.colours
            if self.coloured:
                colours = context.upload(np.concatenate([flat_shading_colours(mesh)
                                                         for mesh in self.meshes]),
                                         usage.STORAGE)
            # The provoking vertices copy their face's first corner, its coordinates too.
            uvs = context.upload(texture_coordinates(
                self.meshes, [mesh.faces[:, 0] for mesh in self.meshes]), usage.STORAGE)
            self._flat = (context.upload(np.concatenate(positions), usage.VERTEX),
                          context.upload(np.concatenate(data), usage.VERTEX),
                          context.upload(np.concatenate(faces), usage.INDEX), colours, uvs)
        return self._flat

    def provoking_buffers(self, context: GpuContext) -> tuple[Any, Any]:
        """Vertex normals and faces for flat mode's vertices (see flat_buffers): each mesh's
        vertices with their own normals and no face, then each face's provoking copy of its
        first corner, with that corner's normal and the face's index in the scene."""
        if self._provoking is None:
            normals, faces, first_face = [], [], 0
            for mesh in self.meshes:
                vertex = vertex_normals(mesh)
                normals += [vertex, vertex[mesh.faces[:, 0]]]
                faces += [np.zeros(len(mesh.vertices), np.uint32),
                          np.arange(first_face, first_face + len(mesh.faces), dtype=np.uint32)]
                first_face += len(mesh.faces)
            usage = context.wgpu.BufferUsage.VERTEX
            self._provoking = (
                context.upload(np.concatenate(normals or [np.zeros((1, 3))]).astype(np.float32),
                               usage),
                context.upload(np.concatenate(faces or [np.zeros(1, np.uint32)]), usage))
        return self._provoking

    def polygon_group(self, context: GpuContext, whole_polygons: bool) -> Any:
        """Vertex normals and each face's polygon corners: whole quads for scan-line
        interpolation, the face's own triangle for screen-space interpolation."""
        if whole_polygons not in self._polygon_groups:
            polygons = np.concatenate([
                face_polygons(mesh, whole_polygons) + np.uint32(offset)
                for mesh, offset in zip(self.meshes, self.vertex_offsets())])
            buffer = context.upload(polygons, context.wgpu.BufferUsage.STORAGE)
            self._polygon_groups[whole_polygons] = context.device.device.create_bind_group(
                layout=context.pipelines.polygon_layout, entries=group_entries("polygons", {
                    "normals": {"buffer": self.normals(context)},
                    "polygons": {"buffer": buffer}}))
        return self._polygon_groups[whole_polygons]

    def wire_group(self, context: GpuContext, viewer: np.ndarray) -> tuple[Any, list[int]]:
        """The wire frame's bind group, with the bands of the edges that need one seen from
        `viewer` (Camera.towards_viewer) written into it; and where each draw's bands start
        (one more: the end)."""
        if self._wire is None:
            meshes = [wire_edges(mesh) for mesh in self.meshes]
            usage = context.wgpu.BufferUsage
            bands = context.upload(np.zeros((sum(len(m.edges) for m in meshes), 2), np.uint32),
                                   usage.STORAGE)
            group = context.device.device.create_bind_group(
                layout=context.pipelines.edge_layout,
                entries=group_entries("edges", {"bands": {"buffer": bands}}))
            self._wire = (meshes, bands, group)
            faces = np.concatenate([mesh.faces for mesh in self.meshes]).astype(np.int64)
            faces += np.repeat(self.vertex_offsets(),
                               [len(mesh.faces) for mesh in self.meshes])[:, None]
            masks = np.concatenate([m.face_masks for m in meshes])
            codes = np.arange(3, dtype=np.uint32)[None, :] | (masks[:, None] << np.uint32(2))
            self.wire_corners = (
                context.upload(relative_positions(self.meshes, self.origin)[faces],
                               usage.VERTEX),
                context.upload(codes, usage.VERTEX))
        meshes, bands, group = self._wire
        seen_from = tuple(float(value) for value in viewer)
        if self._wire_bands is not None and self._wire_bands[0] == seen_from:
            return group, self._wire_bands[1]
        banded = [edges.banded(viewer) + np.uint32(offset)
                  for edges, offset in zip(meshes, self.vertex_offsets())]
        starts = np.cumsum([0] + [len(b) for b in banded]).tolist()
        if starts[-1]:
            context.device.queue.write_buffer(bands, 0, np.concatenate(banded))
        self._wire_bands = (seen_from, starts)
        return group, starts
