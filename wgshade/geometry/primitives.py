"""Rayshade's primitives as triangle meshes, with normals from the implicit surface itself."""

from __future__ import annotations

import itertools
import math

import numpy as np

from wgshade.geometry.mesh import transform_mesh
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Mesh
from wgshade.scene.shapes import perpendicular_frame, polygon_shape


def _check_positive(value: float, what: str) -> None:
    if not value > 0.0:
        raise InputError(f"{what} must be positive, got {value}")


def sphere(radius: float, centre: np.ndarray, subdivisions: int) -> Mesh:
    _check_positive(radius, "sphere radius")
    return icosphere(subdivisions, radius, tuple(centre))


def uv_sphere(radius: float, centre: np.ndarray, slices: int, stacks: int) -> Mesh:
    """A longitude-latitude sphere of slices x stacks polygons (quads, and triangles at the
    poles), with the implicit surface's normals."""
    _check_positive(radius, "sphere radius")
    if slices < 3 or stacks < 2:
        raise InputError("a uv sphere needs at least 3 slices and 2 stacks")
    polar = np.linspace(0.0, math.pi, stacks + 1)[1:-1]
    around = np.linspace(0.0, 2.0 * math.pi, slices, endpoint=False)
    ring = np.stack([np.sin(polar)[:, None] * np.cos(around)[None, :],
                     np.sin(polar)[:, None] * np.sin(around)[None, :],
                     np.repeat(np.cos(polar)[:, None], slices, axis=1)], axis=-1).reshape(-1, 3)
    directions = np.vstack([[0.0, 0.0, 1.0], ring, [0.0, 0.0, -1.0]])
    bottom = len(directions) - 1
    polygons = []
    for column in range(slices):
        following = (column + 1) % slices
        polygons.append([0, 1 + column, 1 + following])
        last = 1 + (stacks - 2) * slices
        polygons.append([bottom, last + following, last + column])
        for row in range(stacks - 2):
            a, b = 1 + row * slices + column, 1 + row * slices + following
            polygons.append([a, a + slices, b + slices, b])
    return Mesh.from_polygons(directions * radius + centre, polygons, directions, "uv sphere")


def box(low: np.ndarray, high: np.ndarray) -> Mesh:
    low, high = np.minimum(low, high), np.maximum(low, high)
    if np.any(high - low <= 0):
        raise InputError("box corners must differ in every coordinate")
    vertices, faces, normals = [], [], []
    for axis in range(3):
        for side, value in ((-1.0, low[axis]), (1.0, high[axis])):
            u, v = [(axis + 1) % 3, (axis + 2) % 3]
            corners = []
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                point = np.empty(3)
                point[axis] = value
                point[u] = (low[u], high[u])[a]
                point[v] = (low[v], high[v])[b]
                corners.append(point)
            base = len(vertices)
            vertices += corners
            normal = np.zeros(3)
            normal[axis] = side
            normals += [normal] * 4
            quad = [0, 1, 2, 3] if side > 0 else [0, 3, 2, 1]
            faces.append([base + i for i in quad])
    return Mesh(np.array(vertices), np.zeros((0, 3), int), np.array(normals), name="box",
                quads=np.array(faces))


def _ring_mesh(points: np.ndarray, normals: np.ndarray, rows: int, columns: int,
               name: str) -> Mesh:
    """A grid of rows x columns points, closed around the columns, into (planar) quads; a
    triangle where one of its rows is a single point (a pointed cone's tip)."""
    grid = points.reshape(rows, columns, 3)
    pointed = [bool(np.all(grid[row] == grid[row, 0])) for row in range(rows)]
    polygons = []
    for row in range(rows - 1):
        for column in range(columns):
            a = row * columns + column
            b = row * columns + (column + 1) % columns
            c, d = a + columns, b + columns
            polygons.append([a, d, c] if pointed[row] else [a, b, d] if pointed[row + 1]
                            else [a, b, d, c])
    return Mesh.from_polygons(points.reshape(-1, 3), polygons, normals.reshape(-1, 3), name)


def cone(base_radius: float, base: np.ndarray, apex_radius: float, apex: np.ndarray,
         segments: int, name: str = "cone") -> Mesh:
    """An open cone (or cylinder) between two circles; normals of the implicit surface."""
    axis = apex - base
    length = float(np.linalg.norm(axis))
    if length == 0.0:
        raise InputError(f"{name} base and apex coincide")
    if base_radius < 0 or apex_radius < 0 or base_radius == apex_radius == 0:
        raise InputError(f"{name} radii must be >= 0 and not both 0")
    u, v, w = perpendicular_frame(axis).T
    angles = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    around = np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v
    slope = (base_radius - apex_radius) / length
    normal = around + slope * w
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    rings = np.stack([base + base_radius * around, apex + apex_radius * around])
    return _ring_mesh(rings, np.stack([normal, normal]), 2, segments, name)


def cylinder(radius: float, base: np.ndarray, apex: np.ndarray, segments: int) -> Mesh:
    _check_positive(radius, "cylinder radius")
    return cone(radius, base, radius, apex, segments, "cylinder")


def disc(radius: float, centre: np.ndarray, normal: np.ndarray, segments: int) -> Mesh:
    _check_positive(radius, "disc radius")
    if np.linalg.norm(normal) == 0:
        raise InputError("disc normal must not be zero")
    u, v, w = perpendicular_frame(normal).T
    angles = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    rim = centre + radius * (np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v)
    vertices = np.vstack([centre, rim])
    faces = [[0, 1 + i, 1 + (i + 1) % segments] for i in range(segments)]
    # One planar face, as Rayshade's disc is: one shade in flat mode, its rim in the wire frame.
    return Mesh(vertices, np.array(faces), np.tile(w, (segments + 1, 1)), name="disc",
                face_polygon=np.zeros(segments, np.int64))


def torus(swept: float, tube: float, centre: np.ndarray, normal: np.ndarray,
          segments: int) -> Mesh:
    _check_positive(swept, "torus swept radius")
    _check_positive(tube, "torus tube radius")
    if np.linalg.norm(normal) == 0:
        raise InputError("torus normal must not be zero")
    u, v, w = perpendicular_frame(normal).T
    around = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    small = max(segments // 2, 8)
    tube_angles = np.linspace(0.0, 2.0 * math.pi, small, endpoint=False)
    radial = np.cos(around)[None, :, None] * u + np.sin(around)[None, :, None] * v
    normals = (np.cos(tube_angles)[:, None, None] * radial
               + np.sin(tube_angles)[:, None, None] * w)
    points = centre + swept * radial + tube * normals
    closed_rows = np.concatenate([points, points[:1]])
    closed_normals = np.concatenate([normals, normals[:1]])
    mesh = _ring_mesh(closed_rows, closed_normals, small + 1, segments, "torus")
    # Weld the seam so the torus is closed (and so drawn with back faces culled).
    faces = mesh.faces % (small * segments)
    return Mesh(mesh.vertices[:small * segments], faces, mesh.normals[:small * segments],
                name="torus", face_polygon=mesh.face_polygon)


def polygon(points: np.ndarray) -> Mesh:
    """A polygon, as a fan of triangles with its plane's normal (Newell's: the corners' summed
    cross products), carrying Rayshade's exact polygon (shapes.polygon_shape) for the trace
    mode's rays."""
    points = np.asarray(points, np.float64)
    if len(points) < 3:
        raise InputError("a polygon needs at least 3 vertices")
    normal = np.sum(np.cross(points, np.roll(points, -1, axis=0)), axis=0)
    if np.linalg.norm(normal) == 0:
        raise InputError("degenerate polygon (zero area)")
    normal /= np.linalg.norm(normal)
    normals = np.tile(normal, (len(points), 1))
    mesh = Mesh.from_polygons(points, [list(range(len(points)))], normals, "poly")
    mesh.shape = polygon_shape(points, normal)
    return mesh


def plane(point: np.ndarray, normal: np.ndarray, half_size: float) -> Mesh:
    """The infinite plane, as a square `half_size` across each way around `point`."""
    if np.linalg.norm(normal) == 0:
        raise InputError("plane normal must not be zero")
    u, v, w = perpendicular_frame(normal).T
    corners = [point + half_size * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1),
                                                                 (-1, 1))]
    return Mesh(np.array(corners), np.zeros((0, 3), int), np.tile(w, (4, 1)), name="plane",
                quads=np.array([[0, 1, 2, 3]]))


# The cube's corners (bit k of the index: the corner's k-th coordinate is 1), cut into six
# tetrahedra round its diagonal from corner 0 to corner 7 (Kuhn's subdivision): every
# tetrahedron walks from 0 to 7 along the cube's edges, one axis at a time.
CUBE_CORNERS = np.array([[(i >> k) & 1 for k in range(3)] for i in range(8)])
KUHN_TETRAHEDRA = np.array([[0, 1 << a, (1 << a) | (1 << b), 7]
                            for a, b in itertools.permutations(range(3), 2)])


def _tetrahedron_cases() -> list[list[tuple[tuple[int, int], ...]]]:
    """For each of the 16 ways a tetrahedron's corners can be in or out (bit i: corner i in),
    the triangles of the surface through it, each three of its edges (corner pairs)."""
    cases = []
    for mask in range(16):
        inside = [i for i in range(4) if mask >> i & 1]
        outside = [i for i in range(4) if not mask >> i & 1]
        if len(inside) in (1, 3):
            lone = inside[0] if len(inside) == 1 else outside[0]
            others = [i for i in range(4) if i != lone]
            cases.append([tuple((lone, other) for other in others)])
        elif len(inside) == 2:
            (a, b), (c, d) = inside, outside
            cases.append([((a, c), (a, d), (b, d)), ((a, c), (b, d), (b, c))])
        else:
            cases.append([])
    return cases


TETRAHEDRON_CASES = _tetrahedron_cases()
# A blob's grid is at most this many cells across (256^3 cells: about a gigabyte of numpy).
MAX_BLOB_CELLS = 256


def blob_field(points: np.ndarray, balls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rayshade's metaball field at points (N, 3) and its gradient: each ball (strength s,
    radius r, centre c) adds s (1 - d^2/r^2)^2 within r of its centre (blob.c)."""
    field = np.zeros(len(points))
    gradient = np.zeros((len(points), 3))
    for strength, radius, *centre in balls:
        offset = points - np.asarray(centre)
        falloff = 1.0 - np.sum(offset * offset, axis=-1) / (radius * radius)
        near = falloff > 0.0
        field += np.where(near, strength * falloff * falloff, 0.0)
        gradient += np.where(near, -4.0 * strength * falloff / (radius * radius), 0.0)[:, None] \
            * offset
    return field, gradient


def blob(threshold: float, balls: np.ndarray, cells: int) -> Mesh:
    """Rayshade's blob: where the metaballs' field (blob_field) reaches `threshold`, each
    ball (strength, radius, x, y, z). Tessellated by marching tetrahedra on a grid of
    `cells` across its longest side, closed and wound outwards, its vertices moved onto the
    surface by Newton's steps, its normals the field's (outwards, against its gradient)."""
    cells = min(cells, MAX_BLOB_CELLS)
    balls = np.asarray(balls, float).reshape(-1, 5)
    if not len(balls):
        raise InputError("a blob needs at least one metaball (strength radius x y z)")
    if not threshold > 0.0:
        raise InputError(f"blob threshold must be above 0, got {threshold:g}")
    if np.any(balls[:, :2] < 1e-5):
        raise InputError("a metaball's strength and radius must be above 0 (Rayshade: "
                         "degenerate metaball)")
    radius, centres = balls[:, 1], balls[:, 2:]
    low, high = (centres - radius[:, None]).min(axis=0), (centres + radius[:, None]).max(axis=0)
    step = float((high - low).max()) / cells
    counts = np.ceil((high - low) / step).astype(int) + 3   # a cell to spare each side
    axes = [low[k] - step + step * np.arange(counts[k]) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    values = blob_field(grid, balls)[0] - threshold   # above 0: inside
    nx, ny, nz = counts
    cubes = np.stack(np.meshgrid(np.arange(nx - 1), np.arange(ny - 1), np.arange(nz - 1),
                                 indexing="ij"), -1).reshape(-1, 3)
    base = (cubes[:, 0] * ny + cubes[:, 1]) * nz + cubes[:, 2]
    corner_offsets = (CUBE_CORNERS[:, 0] * ny + CUBE_CORNERS[:, 1]) * nz + CUBE_CORNERS[:, 2]
    inside = values > 0.0
    edges = []   # each triangle's 3 edges, each 2 grid points
    for tetrahedron in KUHN_TETRAHEDRA:
        corners = base[:, None] + corner_offsets[tetrahedron][None]    # (cubes, 4)
        mask = np.sum(inside[corners] << np.arange(4), axis=1)
        for case in range(1, 15):
            picked = corners[mask == case]
            if not len(picked):
                continue
            for triangle in TETRAHEDRON_CASES[case]:
                edges.append(np.stack([picked[:, list(edge)] for edge in triangle], axis=1))
    if not edges:
        raise InputError(f"the blob's field reaches its threshold {threshold:g} nowhere: it "
                         "has no surface")
    # one vertex for each grid edge the surface crosses, shared by the faces round it
    ends_of = np.sort(np.concatenate(edges), axis=-1)
    keys = ends_of[..., 0].astype(np.int64) * len(grid) + ends_of[..., 1]
    _, first, faces = np.unique(keys.ravel(), return_index=True, return_inverse=True)
    ends = ends_of.reshape(-1, 2)[first]
    va, vb = values[ends[:, 0]], values[ends[:, 1]]
    share = va / (va - vb)
    vertices = grid[ends[:, 0]] + share[:, None] * (grid[ends[:, 1]] - grid[ends[:, 0]])
    for _ in range(2):   # Newton's steps onto the surface, each at most a tenth of a cell
        field, gradient = blob_field(vertices, balls)
        length2 = np.maximum(np.sum(gradient * gradient, axis=-1), 1e-30)
        move = -((field - threshold) / length2)[:, None] * gradient
        size = np.linalg.norm(move, axis=-1, keepdims=True)
        vertices = vertices + move * np.minimum(1.0, 0.1 * step / np.maximum(size, 1e-30))
    gradient = blob_field(vertices, balls)[1]
    normals = -gradient / np.maximum(np.linalg.norm(gradient, axis=-1, keepdims=True), 1e-30)
    faces = faces.reshape(-1, 3)
    corners = vertices[faces]
    winding = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(winding, axis=-1)
    kept = area > 1e-12 * step * step   # (where the surface passes through a grid point)
    faces, winding = faces[kept], winding[kept]
    turned = np.sum(winding * normals[faces].sum(axis=1), axis=-1) < 0.0
    faces[turned] = faces[turned][:, ::-1]
    return Mesh(vertices, faces, normals, name="blob")



# Rayshade's heights at or below this are unset (hf.h's HF_UNSET): no triangle uses them.
HEIGHT_UNSET = -1000.0


def height_field(heights: np.ndarray) -> Mesh:
    """Rayshade's height field (hf.c) over the unit square: heights[y, x] (N x N, N >= 2) at
    (x, y) / (N - 1), each cell two triangles, (x, y) (x+1, y) (x, y+1) and (x+1, y) (x+1, y+1)
    (x, y+1), those with an unset corner left out; each triangle flat, with its own normal, as
    Rayshade's (its corners apart)."""
    size = len(heights)
    y, x = np.meshgrid(np.arange(size), np.arange(size), indexing="ij")
    points = np.column_stack([x.ravel() / (size - 1), y.ravel() / (size - 1),
                              np.asarray(heights, np.float64).ravel()])
    corner = (y[:-1, :-1] * size + x[:-1, :-1]).ravel()
    triangles = np.concatenate([np.column_stack([corner, corner + 1, corner + size]),
                                np.column_stack([corner + 1, corner + size + 1,
                                                 corner + size])])
    triangles = triangles[np.all(points[triangles, 2] > HEIGHT_UNSET, axis=1)]
    if not len(triangles):
        raise InputError("height field has no cell whose corners are all set")
    corners = points[triangles]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    return Mesh(corners.reshape(-1, 3), np.arange(3 * len(triangles)).reshape(-1, 3),
                np.repeat(normals, 3, axis=0), name="heightfield")


def transformed(mesh: Mesh, transform: np.ndarray) -> Mesh:
    """The mesh moved by a 4x4 affine transform, its polygons and colours kept."""
    vertices, faces, normals = transform_mesh(mesh.vertices, mesh.faces, mesh.normals, transform)
    return Mesh(vertices, faces, normals, name=mesh.name, face_polygon=mesh.face_polygon,
                colours=mesh.colours, uvs=mesh.uvs, face_colours=mesh.face_colours,
                shape=None if mesh.shape is None else mesh.shape.transformed(transform))


def icosphere(subdivisions: int = 3, radius: float = 1.0,
              centre: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Mesh:
    """A sphere with normals taken from the implicit surface (the notes' exact normals)."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
    directions = np.asarray(sphere.vertices, dtype=np.float64)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return Mesh(directions * radius + np.asarray(centre), np.asarray(sphere.faces),
                directions, name=f"icosphere({subdivisions})")
