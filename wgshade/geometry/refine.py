"""Mesh refinements that remedy two of the notes' problems of the interpolation models.

Problem 2, the silhouette edge: a coarse mesh's outline is a polygon however its normals are
interpolated. `pn_triangles` replaces each flat triangle with Vlachos, Peters, Boyd and
Mitchell's curved PN triangle (2001): a cubic Bezier triangle through the corners, tangent
there to the planes that the corners' normals give, with normals varying quadratically;
tessellated finely, its outline follows the curve the normals describe.

Problem 5, shared vertices: where a face is subdivided and its neighbour is not, the
neighbour's edge is interpolated from its two ends while the divided side also uses the
vertex in between (a T-junction), so intensity (and, where that vertex is off the edge,
geometry) cracks. `split_t_junctions` splits the undivided neighbours at those vertices.
"""

from __future__ import annotations

import numpy as np

from wgshade.geometry.mesh import vertex_normals
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Mesh

# PN triangles: most segments per edge (each face becomes level^2 triangles)
MAX_PN_LEVEL = 32


def barycentric_grid(level: int) -> tuple[np.ndarray, np.ndarray]:
    """The (w, u, v) weights of a face's grid points, (P, 3), and its sub-triangles (level^2,
    3) as indices into them, wound as the face (w: corner 0, u: corner 1, v: corner 2)."""
    i, j = np.array([(i, j) for j in range(level + 1) for i in range(level + 1 - j)]).T
    index = {(a, b): k for k, (a, b) in enumerate(zip(i.tolist(), j.tolist()))}
    triangles = [(index[a, b], index[a + 1, b], index[a, b + 1])
                 for (a, b) in index if a + b < level]
    triangles += [(index[a + 1, b], index[a + 1, b + 1], index[a, b + 1])
                  for (a, b) in index if a + b < level - 1]
    u, v = i / level, j / level
    return np.stack([1.0 - u - v, u, v], axis=1), np.array(triangles, np.int64)


def welded(points: np.ndarray, normals: np.ndarray, faces: np.ndarray, scale: float
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid points that two faces share along an edge (equal to rounding) made one vertex,
    where their normals agree too (a crease keeps its two sides apart)."""
    quantum = max(scale, 1e-30) * 1e-9
    keys = np.concatenate([np.round(points / quantum), np.round(normals * 1e9)], axis=1)
    _, first, inverse = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return points[first], normals[first], inverse.reshape(-1)[faces]


def pn_triangles(mesh: Mesh, level: int) -> Mesh:
    """The mesh's faces as curved PN triangles, each tessellated into level^2 triangles
    (`level` segments per edge; 1 keeps the faces flat, with their normals). Vertex colours
    and texture coordinates are interpolated linearly; each triangle becomes its own polygon.
    Faces that share an edge share its curve where their corners' normals agree: across a
    crease the two sides may part, as PN triangles do."""
    if not 1 <= level <= MAX_PN_LEVEL:
        raise InputError(f"PN triangle level must be 1 to {MAX_PN_LEVEL}, got {level}")
    faces = np.asarray(mesh.faces, np.int64)
    vertices = np.asarray(mesh.vertices, np.float64)
    unit_normals = vertex_normals(mesh).astype(np.float64)
    p1, p2, p3 = (vertices[faces[:, k]] for k in range(3))
    n1, n2, n3 = (unit_normals[faces[:, k]] for k in range(3))

    def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.sum(a * b, axis=-1, keepdims=True)

    def edge_point(a: np.ndarray, b: np.ndarray, normal_a: np.ndarray) -> np.ndarray:
        """The control point a third of the way from a to b, projected into a's tangent plane."""
        return (2.0 * a + b - dot(b - a, normal_a) * normal_a) / 3.0

    b210, b120 = edge_point(p1, p2, n1), edge_point(p2, p1, n2)
    b021, b012 = edge_point(p2, p3, n2), edge_point(p3, p2, n3)
    b102, b201 = edge_point(p3, p1, n3), edge_point(p1, p3, n1)
    edges_mean = (b210 + b120 + b021 + b012 + b102 + b201) / 6.0
    b111 = edges_mean + (edges_mean - (p1 + p2 + p3) / 3.0) / 2.0

    def edge_normal(a: np.ndarray, b: np.ndarray, normal_a: np.ndarray,
                    normal_b: np.ndarray) -> np.ndarray:
        """The mid-edge normal: the corners' sum reflected in the plane normal to the edge."""
        edge = b - a
        length2 = np.maximum(dot(edge, edge), 1e-300)
        normal = normal_a + normal_b - 2.0 * dot(edge, normal_a + normal_b) / length2 * edge
        return normal / np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-300)

    n110, n011, n101 = edge_normal(p1, p2, n1, n2), edge_normal(p2, p3, n2, n3), \
        edge_normal(p3, p1, n3, n1)
    weights, sub_faces = barycentric_grid(level)
    w, u, v = (weights[None, :, k, None] for k in range(3))   # (1, P, 1) against (F, 1, 3)

    def at(control: np.ndarray) -> np.ndarray:
        return control[:, None, :]

    points = (at(p1) * w ** 3 + at(p2) * u ** 3 + at(p3) * v ** 3
              + 3.0 * (at(b210) * w * w * u + at(b120) * w * u * u + at(b201) * w * w * v
                       + at(b021) * u * u * v + at(b102) * w * v * v + at(b012) * u * v * v)
              + 6.0 * at(b111) * w * u * v)
    normals = (at(n1) * w * w + at(n2) * u * u + at(n3) * v * v
               + at(n110) * w * u + at(n011) * u * v + at(n101) * w * v)
    return _grid_mesh(mesh, level, points, normals)


def subdivided(mesh: Mesh, level: int) -> Mesh:
    """Each face cut into level^2 flat triangles (`level` segments per edge), the faces of
    face f at f level^2 ... (f + 1) level^2 - 1; normals, colours and texture coordinates
    interpolated across each face. Neighbours cut alike share their edges' new vertices, so
    the mesh has no T-junctions where it had none."""
    faces = np.asarray(mesh.faces, np.int64)
    corners = np.asarray(mesh.vertices, np.float64)[faces]                   # (F, 3, 3)
    corner_normals = vertex_normals(mesh).astype(np.float64)[faces]
    weights = barycentric_grid(level)[0]
    return _grid_mesh(mesh, level, np.einsum("pk,fkc->fpc", weights, corners),
                      np.einsum("pk,fkc->fpc", weights, corner_normals))


def _grid_mesh(mesh: Mesh, level: int, points: np.ndarray, normals: np.ndarray) -> Mesh:
    """The mesh of each face's grid of `level` segments an edge, from the grid points'
    positions and normals (F, P, 3): welded where neighbours' grids meet, with the mesh's
    colours and texture coordinates interpolated linearly."""
    faces = np.asarray(mesh.faces, np.int64)
    weights, sub_faces = barycentric_grid(level)
    normals = normals / np.maximum(np.linalg.norm(normals, axis=-1, keepdims=True), 1e-300)
    count = len(weights)
    grid_faces = (sub_faces[None, :, :] + count * np.arange(len(faces))[:, None, None])
    grid_faces = grid_faces.reshape(-1, 3)
    flat_points, flat_normals = points.reshape(-1, 3), normals.reshape(-1, 3)
    vertices = np.asarray(mesh.vertices, np.float64)
    extent = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 1.0
    new_points, new_normals, new_faces = welded(flat_points, flat_normals, grid_faces, extent)

    def interpolated(per_vertex: np.ndarray | None) -> np.ndarray | None:
        if per_vertex is None:
            return None
        values = np.asarray(per_vertex, np.float64)[faces]            # (F, 3, C)
        grid = np.einsum("pk,fkc->fpc", weights, values).reshape(-1, values.shape[-1])
        joined = np.empty((len(new_points), grid.shape[1]))
        joined[new_faces.reshape(-1)] = grid[grid_faces.reshape(-1)]
        return joined

    return Mesh(new_points, new_faces, new_normals, mesh.name,
                colours=interpolated(mesh.colours), uvs=interpolated(mesh.uvs))


def _open_edges(faces: list[list[int]]) -> set[tuple[int, int]]:
    """Edges (a, b), as wound, that no other face has: where T-junctions can be."""
    count: dict[tuple[int, int], int] = {}
    for face in faces:
        for corner in range(3):
            a, b = face[corner], face[(corner + 1) % 3]
            key = (min(a, b), max(a, b))
            count[key] = count.get(key, 0) + 1
    return {(face[corner], face[(corner + 1) % 3]) for face in faces for corner in range(3)
            if count[tuple(sorted((face[corner], face[(corner + 1) % 3])))] == 1}


def split_at_midpoints(mesh: Mesh) -> tuple[Mesh, np.ndarray]:
    """Each face split at those midpoints of its edges that are vertices of the mesh (within
    rounding): the T-junctions where faces of one size meet faces of half their size,
    closed (where a crease keeps two vertices at a midpoint, the one whose normal agrees with
    the edge's); for each face of the result, the face it was cut from. A face with a
    midpoint on edge (a, b) becomes a fan about that midpoint over the rest of its outline."""
    vertices = np.asarray(mesh.vertices, np.float64)
    faces = np.asarray(mesh.faces, np.int64)
    quantum = max(float(np.ptp(vertices, axis=0).max()) if len(vertices) else 1.0, 1e-30) * 1e-9
    keys = np.ascontiguousarray(np.round(vertices / quantum).astype(np.int64)).view(
        np.dtype((np.void, 24))).reshape(-1)
    order = np.argsort(keys)
    midpoints = (vertices[faces] + vertices[np.roll(faces, -1, axis=1)]) / 2   # edge k: k, k+1
    wanted = np.ascontiguousarray(np.round(midpoints / quantum).astype(np.int64)).view(
        np.dtype((np.void, 24))).reshape(len(faces), 3)
    sorted_keys = keys[order]
    low = np.searchsorted(sorted_keys, wanted, "left")
    high = np.searchsorted(sorted_keys, wanted, "right")
    found = np.full(faces.shape, -1)
    # where a crease keeps two vertices at one point, the one on this face's side of it
    edge_normals = None if mesh.normals is None else (
        np.asarray(mesh.normals)[faces] + np.asarray(mesh.normals)[np.roll(faces, -1, axis=1)])
    best = np.full(faces.shape, -np.inf)
    for step in range(int((high - low).max(initial=0))):
        candidate = np.minimum(low + step, len(order) - 1)
        present = low + step < high
        agree = np.ones(faces.shape) if edge_normals is None else np.einsum(
            "fkc,fkc->fk", np.asarray(mesh.normals)[order[candidate]], edge_normals)
        better = present & (agree > best) & (agree > 0.0)
        found = np.where(better, order[candidate], found)
        best = np.where(better, agree, best)
    split = found >= 0
    # turn each face so that its first split edge is edge 0 (a, b)
    turn = np.where(split.any(axis=1), split.argmax(axis=1), 0)
    rows = np.arange(len(faces))[:, None]
    corners = faces[rows, (np.arange(3)[None] + turn[:, None]) % 3]
    middles = found[rows, (np.arange(3)[None] + turn[:, None]) % 3]
    a, b, c = corners.T
    m_ab, m_bc, m_ca = middles.T
    pieces, origins = [faces[~split.any(axis=1)]], [np.nonzero(~split.any(axis=1))[0]]
    for has_bc in (False, True):
        for has_ca in (False, True):
            chosen = np.nonzero((m_ab >= 0) & ((m_bc >= 0) == has_bc)
                                & ((m_ca >= 0) == has_ca))[0]
            if not len(chosen):
                continue
            outline = [b[chosen]] + ([m_bc[chosen]] if has_bc else []) + [c[chosen]] \
                + ([m_ca[chosen]] if has_ca else []) + [a[chosen]]
            for first, second in zip(outline[:-1], outline[1:]):
                pieces.append(np.stack([m_ab[chosen], first, second], axis=1))
                origins.append(chosen)
    return (Mesh(vertices, np.concatenate(pieces), mesh.normals, mesh.name, crease=mesh.crease,
                 colours=mesh.colours, uvs=mesh.uvs), np.concatenate(origins))


def split_t_junctions(mesh: Mesh, tolerance: float = 1e-6) -> Mesh:
    """Each face split at the vertices that lie on its open edges (within `tolerance` of
    the mesh's size, strictly between the edge's ends): the T-junctions of problem 5 closed,
    so that both sides of an edge interpolate through the same vertices. A vertex a little
    off the edge is snapped onto it by the split (the new corners are the vertex itself)."""
    vertices = np.asarray(mesh.vertices, np.float64)
    faces = [[int(k) for k in face] for face in np.asarray(mesh.faces, np.int64)]
    extent = float(np.ptp(vertices, axis=0).max()) if len(vertices) else 1.0
    reach = tolerance * max(extent, 1e-30)
    while True:
        edges = _open_edges(faces)
        candidates = np.array(sorted({k for edge in edges for k in edge}), np.int64)
        split_any = False
        for index, face in enumerate(faces):
            for corner in range(3):
                start, end = face[corner], face[(corner + 1) % 3]
                if (start, end) not in edges or not len(candidates):
                    continue
                a, edge = vertices[start], vertices[end] - vertices[start]
                length2 = float(edge @ edge)
                offsets = vertices[candidates] - a
                t = offsets @ edge / max(length2, 1e-300)
                off = np.linalg.norm(offsets - t[:, None] * edge, axis=1)
                on_edge = (t > 1e-9) & (t < 1.0 - 1e-9) & (off <= reach) & (length2 > 0.0)
                if not on_edge.any():
                    continue
                # the one nearest the edge's start; the rest are split off in later rounds
                split = int(candidates[on_edge][np.argmin(t[on_edge])])
                opposite = face[(corner + 2) % 3]
                faces[index] = [start, split, opposite]
                faces.append([split, end, opposite])
                split_any = True
                break
        if not split_any:
            break
    return Mesh(vertices, np.array(faces, np.int64), mesh.normals, mesh.name,
                crease=mesh.crease, colours=mesh.colours, uvs=mesh.uvs)
