"""Mesh maths in vectorised numpy: checks, normals, polygons, edges and winding. No GPU code
lives here."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from wgshade.scene.errors import MAX_COORDINATE, InputError

if TYPE_CHECKING:
    from wgshade.scene.objects import Mesh


class GeometryWarning(UserWarning):
    """Something in a mesh was repaired; the picture is still rendered."""


def _safe_normalise(vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors and a mask of the rows whose length was zero (those rows stay zero)."""
    lengths = np.linalg.norm(vectors, axis=1)
    zero = ~(lengths > 0.0)
    unit = vectors / np.where(zero, 1.0, lengths)[:, None]
    unit[zero] = 0.0
    return unit, zero


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a x b of (N, 3) arrays: np.cross, without its generality's cost (3x here)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape), np.result_type(a, b))
    np.subtract(a[:, 1] * b[:, 2], a[:, 2] * b[:, 1], out=out[:, 0])
    np.subtract(a[:, 2] * b[:, 0], a[:, 0] * b[:, 2], out=out[:, 1])
    np.subtract(a[:, 0] * b[:, 1], a[:, 1] * b[:, 0], out=out[:, 2])
    return out


def face_cross_products(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(b - a) x (c - a) of each face (a, b, c), in float64: twice the area along the normal."""
    a, b, c = (vertices[faces[:, k]].astype(np.float64) for k in range(3))
    return _cross(b - a, c - a)


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Unit geometric normals by the right-hand rule on each face's winding (zero if degenerate)."""
    return _safe_normalise(face_cross_products(vertices, faces))[0]


def _mix(bits: np.ndarray) -> np.ndarray:
    """SplitMix64's finaliser: every input bit moves about half of the output bits."""
    bits = (bits ^ (bits >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    bits = (bits ^ (bits >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return bits ^ (bits >> np.uint64(31))


def position_ids(vertices: np.ndarray) -> np.ndarray:
    """Each vertex's point as an index (V,): vertices at the very same position (an STL file's
    corners, the copies a crease or a UV seam makes) are one point of the surface."""
    exact = np.ascontiguousarray(np.asarray(vertices, np.float64) + 0.0)  # -0.0 is 0.0
    if len(exact) == 0:
        return np.zeros(0, np.int64)
    bits = exact.view(np.uint64)
    # Sorting by a hash of the coordinates' bits is 4x faster than sorting the coordinates;
    # where two points share a hash (never yet seen), the coordinates themselves are sorted.
    hashed = _mix(_mix(_mix(bits[:, 0]) ^ bits[:, 1]) ^ bits[:, 2])
    order = np.argsort(hashed, kind="stable")
    ordered, ordered_hashes = exact[order], hashed[order]
    new_point = np.any(ordered[1:] != ordered[:-1], axis=1)
    if np.any(new_point & (ordered_hashes[1:] == ordered_hashes[:-1])):
        order = np.lexsort(exact.T[::-1])
        ordered = exact[order]
        new_point = np.any(ordered[1:] != ordered[:-1], axis=1)
    ids = np.empty(len(order), np.int64)
    ids[order] = np.concatenate([[0], np.cumsum(new_point)])
    return ids


def _sum_rows(index: np.ndarray, rows: np.ndarray, count: int) -> np.ndarray:
    return np.stack([np.bincount(index, weights=rows[:, axis], minlength=count)
                     for axis in range(rows.shape[1])], axis=1)


def averaged_vertex_normals(vertices: np.ndarray, faces: np.ndarray,
                            ids: np.ndarray | None = None) -> np.ndarray:
    """The notes' Nv = sum(Ni) / |sum(Ni)| over the unit normals Ni of the faces that share
    the vertex's point (so unmerged corners, as STL stores them, still share a normal).
    `ids`: the vertices' position_ids, where they are known."""
    ids = position_ids(vertices) if ids is None else ids
    summed = _sum_rows(ids[faces.reshape(-1)], np.repeat(face_normals(vertices, faces), 3,
                                                         axis=0), int(ids.max()) + 1)
    normals, zero = _safe_normalise(summed[ids])
    normals[zero] = (0.0, 0.0, 1.0)
    return normals.astype(np.float32)


def _smooth_corner_pairs(faces: np.ndarray, ids: np.ndarray, unit_faces: np.ndarray,
                         crease_cosine: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Pairs of corners (as 3 * face + k) at one point on the two sides of a smooth edge: an
    edge between exactly two faces whose normals differ by no more than the crease angle;
    and the points at an end of an edge that does not join its faces (sharp, or shared by
    more than two faces), where the faces round a point may fall into several fans."""
    points = ids[faces]                                      # (F, 3)
    # Edge k of a face runs from its corner k (numbered 3 * face + k) to its corner k + 1.
    start = np.arange(faces.size)
    end = np.arange(faces.size).reshape(-1, 3)[:, [1, 2, 0]].reshape(-1)
    start_point, end_point = points.reshape(-1), points[:, [1, 2, 0]].reshape(-1)
    low, high = np.minimum(start_point, end_point), np.maximum(start_point, end_point)
    keys = low * (int(ids.max()) + 1) + high
    order = np.argsort(keys)
    keys = keys[order]
    first = np.flatnonzero(np.concatenate([[True], keys[1:] != keys[:-1]]))
    seen = np.diff(np.append(first, len(keys)))
    one, two = order[first[seen == 2]], order[first[seen == 2] + 1]
    unit = unit_faces.astype(np.float32)                     # half the memory to gather
    smooth = np.einsum("ij,ij->i", unit[one // 3], unit[two // 3]) >= crease_cosine
    apart = np.concatenate([one[~smooth], order[first[seen > 2]]])
    split_points = np.unique(np.concatenate([start_point[apart], end_point[apart]]))
    one, two = one[smooth], two[smooth]
    same_way = start_point[one] == start_point[two]          # else the two run opposite ways
    pairs_a = np.concatenate([start[one], end[one]])
    pairs_b = np.concatenate([np.where(same_way, start[two], end[two]),
                              np.where(same_way, end[two], start[two])])
    return pairs_a, pairs_b, split_points


def _components(count: int, pairs_a: np.ndarray, pairs_b: np.ndarray) -> np.ndarray:
    """Connected components of `count` nodes joined by the pairs: each node's smallest member."""
    labels = np.arange(count)
    while True:
        joined = np.minimum(labels[pairs_a], labels[pairs_b])
        updated = labels.copy()
        np.minimum.at(updated, pairs_a, joined)
        np.minimum.at(updated, pairs_b, joined)
        updated = updated[updated]                           # pointer jumping
        if np.array_equal(updated, labels):
            return labels
        labels = updated


def creased_normals(vertices: np.ndarray, faces: np.ndarray, crease_degrees: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Averaged normals that do not cross sharp edges: round each point, the faces joined
    through edges where they meet at no more than `crease_degrees` share the average of their
    unit normals (the notes' Nv over that fan), and a point with several fans is split into one
    vertex each. Returns vertices, faces, normals and each new vertex's source vertex."""
    ids = position_ids(vertices)
    unit_faces = face_normals(vertices, faces)
    pairs_a, pairs_b, split_points = _smooth_corner_pairs(
        faces, ids, unit_faces, math.cos(math.radians(crease_degrees)))
    corner_points = ids[faces.reshape(-1)]
    # Round a point with no sharp edge all faces form one fan (numbered after the corners);
    # only the corners at the other points are joined into fans edge by edge.
    at_split = np.zeros(int(ids.max()) + 1, bool)
    at_split[split_points] = True
    fan = faces.size + corner_points
    loose = np.flatnonzero(at_split[corner_points])
    if len(loose):
        local = np.full(faces.size, -1)
        local[loose] = np.arange(len(loose))
        joined = at_split[corner_points[pairs_a]]
        fan[loose] = loose[_components(len(loose), local[pairs_a[joined]],
                                       local[pairs_b[joined]])]
    fan_count = faces.size + len(at_split)
    fan_normals, zero = _safe_normalise(_sum_rows(fan, np.repeat(unit_faces, 3, axis=0),
                                                  fan_count))
    corner_normals = fan_normals[fan]
    corner_normals[zero[fan]] = np.repeat(unit_faces, 3, axis=0)[zero[fan]]
    # One vertex for each source vertex and fan: a file's own split corners stay split.
    keys = faces.reshape(-1).astype(np.int64) * fan_count + fan
    unique_keys, first, new_faces = np.unique(keys, return_index=True, return_inverse=True)
    source = unique_keys // fan_count
    return (vertices[source], new_faces.reshape(-1, 3).astype(np.uint32),
            corner_normals[first].astype(np.float32), source)


def validate_mesh(vertices: object, faces: object, normals: object | None, name: str
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None,
                             np.ndarray | None]:
    """Check shapes and values; drop degenerate faces and repair bad normals, with a warning.
    Returns vertices, faces, normals, and the indices of the faces and of the vertices kept
    (None: all)."""
    vertices = np.ascontiguousarray(vertices, dtype=np.float64)
    faces_array = np.asarray(faces)
    if vertices.ndim != 2 or vertices.shape[1] != 3:
        raise InputError(f"{name}: vertices must have shape (N, 3), got {vertices.shape}")
    if faces_array.size == 0:
        faces_array = faces_array.reshape(0, 3)
    if faces_array.ndim != 2 or faces_array.shape[1] != 3:
        raise InputError(f"{name}: faces must be triangles of shape (F, 3), got {faces_array.shape}")
    if not np.issubdtype(faces_array.dtype, np.integer):
        raise InputError(f"{name}: face indices must be integers")
    if len(faces_array) == 0:
        raise InputError(f"{name}: the mesh has no faces")
    if faces_array.min() < 0 or faces_array.max() >= len(vertices):
        raise InputError(f"{name}: face indices out of range (0..{len(vertices) - 1})")
    faces_array = np.ascontiguousarray(faces_array, dtype=np.uint32)
    kept_vertices = None
    if not np.all(np.isfinite(vertices)):
        # Non-finite vertices that no face uses would still poison the bounds: drop them all.
        referenced, remap = np.unique(faces_array, return_inverse=True)
        if len(referenced) < len(vertices):
            warnings.warn(f"{name}: dropped {len(vertices) - len(referenced)} vertices that no "
                          "face uses", GeometryWarning, stacklevel=3)
            vertices = np.ascontiguousarray(vertices[referenced])
            faces_array = remap.reshape(-1, 3).astype(np.uint32)
            kept_vertices = referenced
            if normals is not None:
                normals = np.asarray(normals)[referenced]
        if not np.all(np.isfinite(vertices)):
            raise InputError(f"{name}: vertex coordinates must be finite (found NaN or "
                             "infinity)")
    if len(vertices) and np.abs(vertices).max() > MAX_COORDINATE:
        raise InputError(f"{name}: vertex coordinates too large (at most {MAX_COORDINATE:g})")

    cross = face_cross_products(vertices, faces_array)
    # In float64, as the host keeps the coordinates: a small face far from the origin has
    # its area still (the device sees coordinates relative to the scene).
    degenerate = ~(np.einsum("ij,ij->i", cross, cross) > 0.0)
    if degenerate.all():
        raise InputError(f"{name}: every face is degenerate (zero area)")
    kept = None
    if degenerate.any():
        warnings.warn(f"{name}: dropped {int(degenerate.sum())} degenerate (zero-area) faces",
                      GeometryWarning, stacklevel=3)
        kept = np.flatnonzero(~degenerate)
        faces_array = np.ascontiguousarray(faces_array[kept])

    if normals is not None:
        normal_array = np.asarray(normals, dtype=np.float64)
        if normal_array.shape != vertices.shape:
            raise InputError(f"{name}: normals must have the shape of the vertices "
                             f"{vertices.shape}, got {normal_array.shape}")
        normal_array = np.where(np.isfinite(normal_array), normal_array, 0.0)
        unit, zero = _safe_normalise(normal_array)
        referenced = np.zeros(len(vertices), dtype=bool)
        referenced[faces_array.reshape(-1)] = True
        bad = zero & referenced
        if bad.any():
            warnings.warn(f"{name}: replaced {int(bad.sum())} zero-length or non-finite vertex "
                          "normals by averaged face normals", GeometryWarning, stacklevel=3)
            unit[bad] = averaged_vertex_normals(vertices, faces_array)[bad]
        normals = unit.astype(np.float32)
    return vertices, faces_array, normals, kept, kept_vertices


def checked_colours(colours: object, rows: int, name: str, per: str = "vertex") -> np.ndarray:
    """RGB rows (0 to 1; 8-bit values divided by 255) of `rows` RGB or RGBA colours, one
    `per` vertex (or face)."""
    array = np.asarray(colours)
    if array.ndim != 2 or array.shape[0] != rows or array.shape[1] not in (3, 4):
        raise InputError(f"{name}: {per} colours must have one RGB or RGBA row per {per} "
                         f"({rows}, 3), got {array.shape}")
    if np.issubdtype(array.dtype, np.integer):
        rgb = array[:, :3].astype(np.float64) / 255.0
    else:
        rgb = np.asarray(array[:, :3], dtype=np.float64)
    if not np.all(np.isfinite(rgb)) or rgb.min() < 0.0 or rgb.max() > 1.0:
        raise InputError(f"{name}: colours must run from 0 to 1 (or be 8-bit integers)")
    return np.ascontiguousarray(rgb)


def checked_uvs(uvs: object, rows: int, name: str) -> np.ndarray:
    """Finite (U, V) rows, one per vertex."""
    array = np.asarray(uvs, dtype=np.float64)
    if array.ndim != 2 or array.shape != (rows, 2) or not np.all(np.isfinite(array)):
        raise InputError(f"{name}: uvs must be finite (U, V) pairs, one per vertex ({rows}, 2), "
                         f"got {array.shape}")
    return np.ascontiguousarray(array)


def orient_by_normals(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """Faces wound to agree with their vertex normals: a face whose right-hand normal points
    away from the sum of its corners' normals has two corners swapped. Rayshade does the same
    (triangle.c, by the first corner's normal): the normals are trusted over the winding, so
    that the side the normals face is the front, in culling and two-sided lighting alike."""
    summed = normals[faces].astype(np.float64).sum(axis=1)
    against = np.einsum("ij,ij->i", face_cross_products(vertices, faces), summed) < 0.0
    if not against.any():
        return faces
    faces = faces.copy()
    faces[against] = faces[against][:, [0, 2, 1]]
    return faces


def _polygon_index(mesh: Mesh) -> tuple[np.ndarray, int]:
    """Each face's polygon as 0..P-1, and P."""
    if mesh.face_polygon is None:
        return np.arange(len(mesh.faces)), len(mesh.faces)
    labels, index = np.unique(mesh.face_polygon, return_inverse=True)
    return index.reshape(-1), len(labels)


def polygon_means(mesh: Mesh, values: np.ndarray) -> np.ndarray:
    """Each face's polygon's mean of per-vertex `values` (V, k) over its distinct corners."""
    values = np.asarray(values, np.float64)
    if mesh.face_polygon is None:  # every triangle its own polygon
        return values[mesh.faces].mean(axis=1)
    polygon, count = _polygon_index(mesh)
    vertex_count = len(mesh.vertices)
    pairs = np.unique(np.repeat(polygon, 3) * vertex_count + mesh.faces.reshape(-1))
    owner, vertex = np.divmod(pairs, vertex_count)
    corner_count = np.bincount(owner, minlength=count)
    return (_sum_rows(owner, values[vertex], count) / corner_count[:, None])[polygon]


def polygon_shading(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Each face's polygon's centroid (the mean of its distinct corners) and unit normal (of
    the polygon's summed cross products: its area vector), (F, 3) each."""
    if mesh.face_polygon is None:
        return polygon_means(mesh, mesh.vertices), face_normals(mesh.vertices, mesh.faces)
    polygon, count = _polygon_index(mesh)
    normal_sum = _sum_rows(polygon, face_cross_products(mesh.vertices, mesh.faces), count)
    return polygon_means(mesh, mesh.vertices), _safe_normalise(normal_sum)[0][polygon]


@dataclass
class WireEdges:
    """A mesh's polygon edges for the wire frame (see wgsl/raster/wireframe.wgsl).

    Each face draws the polygon edges among its own three, inside itself (`face_masks`: bit k
    for the edge opposite corner k); an edge with faces on only one side of it in the picture
    (a boundary, a silhouette) also gets a band outside, drawn from `edges`."""

    edges: np.ndarray        # (E, 2) vertex pairs of the polygon edges, each once
    first_face: np.ndarray   # (E,) the faces beside each edge (the first twice where the edge
    second_face: np.ndarray  # has no second one)
    always: np.ndarray       # (E,) boundary or non-manifold edges: banded from any view
    face_masks: np.ndarray   # (F,) uint32
    face_planes: np.ndarray  # (F, 4) unit normal n and -n.p: n.eye - n.p > 0 faces the eye

    def banded(self, viewer: np.ndarray) -> np.ndarray:
        """The edges seen from `viewer` with faces on one side only: boundaries and
        silhouettes (between a face turned to the viewer and one turned away). `viewer` is
        homogeneous: the eye (x, y, z, 1), or a direction towards a viewer at infinity (w 0)."""
        facing = self.face_planes @ np.asarray(viewer, np.float64) > 0.0
        silhouette = facing[self.first_face] != facing[self.second_face]
        return np.ascontiguousarray(self.edges[self.always | silhouette])


def wire_edges(mesh: Mesh) -> WireEdges:
    ids = mesh.point_ids
    faces = ids[mesh.faces]                 # by points: unmerged corners share their edges
    vertex_count = int(ids.max()) + 1
    point_vertex = np.zeros(vertex_count, np.int64)
    point_vertex[ids] = np.arange(len(ids))
    # Edge k of a face is the one opposite its corner k.
    corner_pairs = faces[:, [1, 2, 2, 0, 0, 1]].reshape(-1, 2)
    sorted_pairs = np.sort(corner_pairs, axis=1)
    keys = sorted_pairs[:, 0] * vertex_count + sorted_pairs[:, 1]
    face_of = np.repeat(np.arange(len(faces)), 3)
    drawn = np.ones(len(keys), bool)
    if mesh.face_polygon is not None:
        polygon, count = _polygon_index(mesh)
        owned, seen = np.unique(keys * count + np.repeat(polygon, 3), return_counts=True)
        drawn = ~np.isin(keys, owned[seen > 1] // count)  # diagonals of a polygon's fan
    masks = (drawn.reshape(-1, 3) * np.array([1, 2, 4])).sum(axis=1).astype(np.uint32)
    order = np.argsort(keys[drawn], kind="stable")
    drawn_keys, drawn_faces = keys[drawn][order], face_of[drawn][order]
    unique_keys, first, seen = np.unique(drawn_keys, return_index=True, return_counts=True)
    first_face = drawn_faces[first]
    second_face = np.where(seen >= 2, drawn_faces[np.minimum(first + 1, len(drawn_faces) - 1)],
                           first_face)
    normals = face_normals(mesh.vertices, mesh.faces)
    points = mesh.vertices[mesh.faces[:, 0]].astype(np.float64)
    return WireEdges(
        edges=point_vertex[np.column_stack(np.divmod(unique_keys, vertex_count))].astype(
            np.uint32),
        first_face=first_face, second_face=second_face, always=seen != 2, face_masks=masks,
        face_planes=np.column_stack([normals, -np.einsum("ij,ij->i", normals, points)]))


def flat_shading_vertices(mesh: Mesh, origin: np.ndarray
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertex data for constant shading in one indexed draw: the mesh's vertices followed by
    one new vertex per face (a copy of its first corner, to be its provoking vertex), each
    with its polygon's (centroid, unit normal), zero for the shared vertices; and the faces
    re-indexed to start at their own vertex. Returns (positions, face data (N, 6), faces),
    points relative to `origin`. (flat_shading_colours gives the same vertices' colours.)"""
    vertices, faces = mesh.vertices, mesh.faces
    own = np.arange(len(vertices), len(vertices) + len(faces), dtype=np.uint32)
    positions = (np.concatenate([vertices, vertices[faces[:, 0]]]) - origin).astype(np.float32)
    face_data = np.zeros((len(positions), 6), np.float32)
    centroids, normals = polygon_shading(mesh)
    face_data[len(vertices):, :3], face_data[len(vertices):, 3:] = centroids - origin, normals
    indexed = np.column_stack([own, faces[:, 1], faces[:, 2]]).astype(np.uint32)
    return positions, face_data, indexed


def flat_shading_colours(mesh: Mesh) -> np.ndarray:
    """The colours of flat_shading_vertices' vertices: each provoking vertex its face's colour
    or else its polygon's mean colour (white without vertex colours), the shared ones their
    own."""
    colours = mesh.colours if mesh.colours is not None else np.ones((len(mesh.vertices), 3))
    faces = mesh.face_colours if mesh.face_colours is not None else polygon_means(mesh, colours)
    return np.concatenate([colours, faces]).astype(np.float32)


def face_polygons(mesh: Mesh, whole_polygons: bool = True) -> np.ndarray:
    """(F, 4) corners, in order round it, of the polygon each face belongs to where that is a
    quad (two triangles sharing an edge), else of the triangle with its last corner repeated.
    With `whole_polygons` False, every face is its own triangle."""
    faces = mesh.faces.astype(np.int64)
    corners = np.column_stack([faces, faces[:, 2]])
    if not whole_polygons or mesh.face_polygon is None:
        return corners.astype(np.uint32)
    polygon, count = _polygon_index(mesh)
    members = np.bincount(polygon, minlength=count)
    order = np.argsort(polygon, kind="stable")
    starts = np.concatenate([[0], np.cumsum(members)[:-1]])
    quads = np.flatnonzero(members == 2)
    first, second = order[starts[quads]], order[starts[quads] + 1]
    a, b = faces[first], faces[second]
    in_second = (a[:, :, None] == b[:, None, :]).any(axis=2)           # (Q, 3)
    in_first = (b[:, :, None] == a[:, None, :]).any(axis=2)
    shares_an_edge = (in_second.sum(axis=1) == 2) & (in_first.sum(axis=1) == 2)
    a, b, in_second, in_first = a[shares_an_edge], b[shares_an_edge], \
        in_second[shares_an_edge], in_first[shares_an_edge]
    rows = np.arange(len(a))
    alone = np.argmin(in_second, axis=1)        # the first face's corner off the shared edge
    fourth = b[rows, np.argmin(in_first, axis=1)]
    # Round the first face from its lone corner, the fourth corner put into the shared edge.
    quad = np.column_stack([a[rows, alone], a[rows, (alone + 1) % 3], fourth,
                            a[rows, (alone + 2) % 3]])
    corners[first[shares_an_edge]] = quad
    corners[second[shares_an_edge]] = quad
    return corners.astype(np.uint32)


def vertex_normals(mesh: Mesh) -> np.ndarray:
    """The mesh's own normals where it has them, otherwise the notes' averaged normals."""
    if mesh.normals is not None:
        return mesh.normals
    return averaged_vertex_normals(mesh.vertices, mesh.faces, mesh.point_ids)


def closed_winding(faces: np.ndarray, vertices: np.ndarray,
                   ids: np.ndarray | None = None) -> int:
    """+1 for a closed, consistently wound mesh of positive volume (its faces turned out), -1
    for one wound inside out (negative volume: its normals point in), 0 for any other mesh.
    Corners are joined by their points, so unmerged (STL) and creased meshes count."""
    ids = position_ids(vertices) if ids is None else ids
    count = int(ids.max()) + 1
    edges = ids[faces[:, [0, 1, 1, 2, 2, 0]]].reshape(-1, 2)
    forward = np.sort(edges[:, 0] * count + edges[:, 1])
    backward = np.sort(edges[:, 1] * count + edges[:, 0])
    if np.any(forward[1:] == forward[:-1]) or not np.array_equal(forward, backward):
        return 0
    # Tetrahedra from a point of the mesh itself: far from the origin the volume keeps its sign.
    a, b, c = (vertices[faces[:, k]].astype(np.float64) - vertices[faces[0, 0]]
               for k in range(3))
    volume = np.einsum("ij,ij->i", a, _cross(b, c)).sum()
    return 1 if volume > 0.0 else -1 if volume < 0.0 else 0


def is_closed(faces: np.ndarray, vertices: np.ndarray) -> bool:
    """True for a closed, consistently wound mesh of positive volume: back faces are then hidden."""
    return closed_winding(faces, vertices) > 0


def transform_mesh(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None,
                   transform: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Apply a 4x4 affine transform; normals by the inverse transpose, winding kept outward."""
    transform = np.asarray(transform, dtype=np.float64)
    linear = transform[:3, :3]
    moved = vertices.astype(np.float64) @ linear.T + transform[:3, 3]
    if normals is not None:
        normals = _safe_normalise(normals.astype(np.float64) @ np.linalg.inv(linear))[0]
    if np.linalg.det(linear) < 0:
        faces = faces[:, [0, 2, 1]]  # a mirror turns the winding round (first corners kept)
    return moved, np.ascontiguousarray(faces), normals
