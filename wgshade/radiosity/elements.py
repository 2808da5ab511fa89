"""Radiosity's elements: each surface cut into patches and elements, refined where the solution varies, and the occluders rays may meet.

Surfaces are two-sided, as in Rayshade and as the raster draws them: an open surface
receives and reflects on both sides, a closed one (wound out, or `cull`) outside only. Each
side is a surface of its own: the back of an open patch is a patch of its own (its twin's
corners wound the other way, its normal turned round, no emission) with elements of its own,
after all the front ones. A back that no point of the scene and no light lies behind sees
nothing: its radiosity is 0 and it is left out of the solve (a room's walls' outsides)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wgshade.geometry.mesh import closed_winding, face_cross_products, vertex_normals
from wgshade.geometry.refine import barycentric_grid, split_at_midpoints, subdivided, welded
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Mesh, Object, Scene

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
PLANE_TOLERANCE = 1e-6            # of the scene's size: a point this near a plane is on it
OCCLUDER_TEST_LIMIT = 5e7         # triangles x points tested for blocking nothing, at most
ELEMENT_DTYPE = np.dtype([(name, "<f4", (4,)) for name in
                          ("a", "b", "c", "centre", "normal", "reflectance")])


@dataclass
class Elements:
    """The scene's elements (E triangles), object by object in the scene's order, each
    patch's (level^2 of them) consecutive, then the backs of open surfaces' patches (those
    that can see something) and their elements in the same order, and the picture's meshes
    of the fronts."""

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
    two_sided: np.ndarray      # (objects,) whether each object receives on both sides
    # (B,) each back patch's twin, the front patch it is the back of (the same elements, the
    # same level)
    twins: np.ndarray
    back_of: np.ndarray        # (starts[-1],) each front element's back element, or -1

    def back_values(self, values: np.ndarray, front: np.ndarray) -> np.ndarray:
        """The values (of every element) of the backs of the front elements `front`: 0 where
        a back sees nothing (and was left out)."""
        backs = self.back_of[front]
        return np.where((backs >= 0)[:, None], values[np.maximum(backs, 0)], 0.0)

    @property
    def centres(self) -> np.ndarray:
        return self.corners.mean(axis=1)

    @property
    def slots(self) -> np.ndarray:
        """(E,) each element's place on the device: ELEMENTS_PER_PATCH places a patch."""
        firsts = np.searchsorted(self.patch_of, np.arange(len(self.patch_areas)))
        return self.patch_of * ELEMENTS_PER_PATCH + np.arange(len(self.patch_of)) \
            - firsts[self.patch_of]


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


def two_sided(obj: Object) -> bool:
    """Whether the object receives and reflects on both sides: where the raster draws it
    without culling (open, or closed but wound inside out), not a closed one's outside."""
    if obj.cull is not None:
        return not obj.cull
    return closed_winding(obj.mesh.faces, obj.mesh.vertices, obj.mesh.point_ids) <= 0


def _scene_points(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """The scene's vertices and lights' positions (N, 3), and its lights' directions
    towards them at infinity (D, 3)."""
    points = [obj.mesh.vertices for obj in scene.objects]
    points += [np.asarray(light.position, np.float64)[None] for light in scene.lights
               if light.position is not None]
    directions = [np.asarray(light.direction, np.float64) for light in scene.lights
                  if light.position is None and light.direction is not None]
    return (np.concatenate(points).astype(np.float64) if points else np.zeros((0, 3)),
            np.array(directions, np.float64).reshape(-1, 3))


def _see_behind(scene: Scene, corners: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """(P,) whether anything (a point of the scene, a light) lies behind each patch's plane:
    a patch's back sees nothing where not (every surface lies on or before the plane).
    Points within rounding (PLANE_TOLERANCE of the scene's size) of the plane count as on it;
    past OCCLUDER_TEST_LIMIT every patch is taken to see something."""
    points, directions = _scene_points(scene)
    behind = np.any(directions @ normals.T < 0.0, axis=0) if len(directions) else \
        np.zeros(len(corners), bool)
    if len(corners) * len(points) > OCCLUDER_TEST_LIMIT:
        return np.ones(len(corners), bool)
    low, high = scene.bounds()
    tolerance = PLANE_TOLERANCE * max(float(np.max(high - low)), 1e-12)
    for start in range(0, len(corners), 256):
        chunk = slice(start, start + 256)
        heights = np.einsum("tpc,tc->tp", points[None] - corners[chunk, None, 0], normals[chunk])
        behind[chunk] |= heights.min(axis=1, initial=0.0) < -tolerance
    return behind


def mesh_elements(scene: Scene, size: float, levels: np.ndarray | int | None = None
                  ) -> Elements:
    """Each object cut into patches no longer a side than `size` (within MAX_LEVEL), each
    patch p into levels[p]^2 elements (one level for all where a number,
    ELEMENT_LEVELS[0]^2 where not given; an array as long as the front patches, or as an
    Elements' `levels`: a back patch is cut as its twin)."""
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
    levels = np.full(count, levels) if np.isscalar(levels) else np.asarray(levels)[:count]
    sided = np.array([two_sided(obj) for obj in scene.objects], bool)
    patch_object = np.repeat(np.arange(len(patch_meshes)), [len(m.faces) for m in patch_meshes])
    twins = np.nonzero(sided[patch_object] & _see_behind(scene, patch_corners, patch_normals)
                       )[0] if count else np.zeros(0, np.int64)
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
    reflectance, emission = per_object[object_of, 0], per_object[object_of, 1]
    # the backs: each twin's elements again, wound the other way, emitting nothing
    twin_elements = np.concatenate([np.zeros(0, np.int64)] + [
        np.arange(firsts[twin], firsts[twin + 1]) for twin in twins])
    back_of = np.full(len(patch_of), -1, np.int64)
    back_of[twin_elements] = len(patch_of) + np.arange(len(twin_elements))
    turned = [0, 2, 1]
    patch_normals = np.concatenate([patch_normals, -patch_normals[twins]])
    patch_of = np.concatenate([patch_of, count + np.repeat(np.arange(len(twins)),
                                                           levels[twins] ** 2)])
    cross = np.concatenate([cross, -cross[twin_elements]])
    return Elements(patch_corners=np.concatenate([patch_corners, patch_corners[twins][:, turned]]),
                    patch_normals=patch_normals,
                    patch_areas=np.concatenate([patch_areas, patch_areas[twins]]),
                    levels=np.concatenate([levels, levels[twins]]), patch_of=patch_of,
                    patch_starts=patch_starts,
                    corners=np.concatenate([corners, corners[twin_elements][:, turned]]),
                    normals=patch_normals[patch_of], areas=np.linalg.norm(cross, axis=1) / 2,
                    reflectance=np.concatenate([reflectance, reflectance[twin_elements]]),
                    emission=np.concatenate([emission, np.zeros_like(emission[twin_elements])]),
                    meshes=meshes, shown_from=shown_from, starts=starts,
                    occluders=occluders(scene), two_sided=sided, twins=twins, back_of=back_of)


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
        backs = elements.back_of[faces_elements]
        for side, shown in ((faces_elements, values[faces_elements]),
                            (backs, elements.back_values(values, faces_elements))):
            at_vertices = vertex_radiosity(mesh, shown)
            off = np.abs(shown - at_vertices[mesh.faces].mean(axis=1)).max(axis=1)
            kept = side >= 0
            np.maximum.at(error, side[kept], off[kept])
    worst = np.zeros(len(elements.patch_areas))
    np.maximum.at(worst, elements.patch_of, error)
    # a patch and its back are cut alike (the same elements, wound the other way)
    fronts = len(elements.patch_areas) - len(elements.twins)
    worst[elements.twins] = np.maximum(worst[elements.twins], worst[fronts:])
    worst[fronts:] = worst[elements.twins]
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
