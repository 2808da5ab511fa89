"""The trace mode's shadows by an independent numpy ray tracer: which points see each light,
by brute force over every triangle, and the model lit by those alone."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from reference import raycast, same_within

from wgshade.geometry.mesh import vertex_normals
from wgshade.geometry.primitives import box, icosphere
from wgshade.model.illumination import illuminate, normalise, to_pixels, view_vectors
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Csg, Mesh, Object, Scene
from wgshade.trace.offsets import RAY_OFFSET_SHARE

BALL = Material(ambient=(0.1, 0.05, 0.05), diffuse=(0.8, 0.3, 0.2), specular=(0.5, 0.5, 0.5),
                specpow=20.0)
FLOOR = Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.7, 0.7), specular=(0.0, 0.0, 0.0))


def ball_on_floor(lights: list[Light], floor: Material = FLOOR, size: int = 96) -> Scene:
    return Scene(objects=[Object(icosphere(2, 0.8, (0.0, 0.0, 0.8)), BALL),
                          Object(box(np.array([-3.0, -3.0, -0.1]), np.array([3.0, 3.0, 0.0])),
                                 floor)],
                 lights=lights,
                 camera=Camera(eye=(0.5, -6.0, 3.5), look=(0.0, 0.0, 0.4), fov=50.0,
                               width=size, height=size * 3 // 4))


OffsetRule = Callable[[np.ndarray], np.ndarray]


def offset_rule(vertices: np.ndarray, eye: Sequence[float]) -> OffsetRule:
    """How far off its surface the renderer starts a ray from each of (N, 3) points: a share
    of the point's largest coordinate as the device keeps it (relative to the bounds' point
    nearest the world's origin) and of its distance from the eye (trace.wgsl's offset_at)."""
    origin = np.clip(0.0, vertices.min(axis=0), vertices.max(axis=0))

    def offsets(points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, np.float64).reshape(-1, 3)
        return RAY_OFFSET_SHARE * (np.abs(points - origin).max(axis=-1)
                                   + np.linalg.norm(points - np.asarray(eye), axis=-1))

    return offsets


def light_path(points: np.ndarray, light: Light, offset_at: OffsetRule
               ) -> tuple[np.ndarray, np.ndarray]:
    """Each point's unit direction to the light, and how far a shadow ray from it may go:
    to the light, less the point's offset and a point light's own."""
    if light.position is None:
        return (np.broadcast_to(np.asarray(light.direction), points.shape).copy(),
                np.full(len(points), 1e20) - offset_at(points))
    towards = np.asarray(light.position) - points
    distance = np.linalg.norm(towards, axis=-1)
    return towards / distance[:, None], distance - offset_at(points) - offset_at(
        np.asarray(light.position))[0]


def sees_light(points: np.ndarray, normals: np.ndarray, light: Light, vertices: np.ndarray,
               faces: np.ndarray, offset_at: OffsetRule) -> np.ndarray:
    """1 where the segment from each point (moved off its surface) to the light crosses no
    triangle, by testing every triangle."""
    direction, reach = light_path(points, light, offset_at)
    side = np.where(np.sum(normals * direction, axis=-1, keepdims=True) >= 0, normals, -normals)
    distance, _, _ = nearest(points + side * offset_at(points)[:, None], direction, vertices,
                             faces)
    return (~(distance < reach)).astype(float)


def traced_reference(scene: Scene) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Expected pixels, a mask of pixels away from edges and shadow edges, and each light's
    visibility per pixel."""
    meshes = [obj.mesh for obj in scene.objects]
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes])
    first_faces = np.cumsum([0] + [len(m.faces) for m in meshes])
    vertices = np.concatenate([m.vertices for m in meshes]).astype(np.float64)
    faces = np.concatenate([m.faces + o for m, o in zip(meshes, offsets)])
    hits = raycast(scene.camera, vertices, faces)
    hit = hits.face >= 0
    obj = np.where(hit, np.searchsorted(first_faces, hits.face, side="right") - 1, -1)
    smooth = np.concatenate([vertex_normals(m) for m in meshes]).astype(np.float64)
    normal = normalise(np.sum(hits.weights[..., None] * smooth[faces[np.maximum(hits.face, 0)]],
                              axis=-2))
    points, normals = hits.points[hit], normal[hit]
    offset_at = offset_rule(vertices, scene.camera.eye)
    visible = [sees_light(points, normals, light, vertices, faces, offset_at)
               for light in scene.lights]
    expected = np.zeros(hits.face.shape + (3,))
    views = view_vectors(points, scene.camera, scene.options.viewer)
    for index, item in enumerate(scene.objects):
        mine = obj[hit] == index
        light_masks = [v[mine] for v in visible]
        expected[np.flatnonzero(hit.ravel())[mine] // hit.shape[1],
                 np.flatnonzero(hit.ravel())[mine] % hit.shape[1]] = illuminate(
            points[mine], normals[mine], views[mine], item.material, scene.lights,
            scene.ambient, scene.options.specular, scene.options.power,
            visibility=light_masks if item.material.shadowed else None)
    visibility = np.zeros((len(scene.lights),) + hit.shape)
    for index, v in enumerate(visible):
        visibility[index][hit] = v
    keep = same_within(obj) & hit
    for v in visibility:
        keep &= same_within((v * 2).astype(int))
    return to_pixels(expected), keep, visibility


def nearest(origins: np.ndarray, directions: np.ndarray, vertices: np.ndarray,
            faces: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, face, (u, v)) of the nearest triangle on each ray (N rays), by testing them all;
    face -1 where a ray meets none."""
    best = np.full(len(origins), np.inf)
    face = np.full(len(origins), -1)
    weights = np.zeros((len(origins), 2))
    for index, (a, b, c) in enumerate(vertices[faces]):
        edge1, edge2 = b - a, c - a
        p = np.cross(directions, edge2)
        det = p @ edge1
        with np.errstate(divide="ignore", invalid="ignore"):
            s = origins - a
            u = np.sum(p * s, axis=-1) / det
            q = np.cross(s, edge1)
            v = np.sum(directions * q, axis=-1) / det
            t = (q @ edge2) / det
        hit = (np.abs(det) > 1e-12) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < best)
        best = np.where(hit, t, best)
        face = np.where(hit, index, face)
        weights[hit] = np.stack([u, v], axis=-1)[hit]
    return best, face, weights


def ray_crossings(origins: np.ndarray, directions: np.ndarray, corners: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each ray's (N) distance to each triangle (F, 3 corners, 3): t (N, F), inf where it
    misses, and the barycentric (u, v) there. Only rays that meet the triangles' box are
    tested."""
    t = np.full((len(origins), len(corners)), np.inf)
    u, v = np.zeros_like(t), np.zeros_like(t)
    low, high = corners.min(axis=(0, 1)) - 1e-6, corners.max(axis=(0, 1)) + 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        slabs = np.stack([(low - origins) / directions, (high - origins) / directions])
    near = np.nanmax(np.min(slabs, axis=0), axis=-1)
    far = np.nanmin(np.max(slabs, axis=0), axis=-1)
    rays = np.flatnonzero((near <= far) & (far > 0))
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    edge1, edge2 = b - a, c - a
    for chunk in np.array_split(rays, max(1, len(rays) // 512)):
        o, d = origins[chunk][:, None, :], directions[chunk][:, None, :]
        p = np.cross(d, edge2[None])
        det = np.sum(p * edge1[None], axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = o - a[None]
            uu = np.sum(p * s, axis=-1) / det
            q = np.cross(s, edge1[None])
            vv = np.sum(d * q, axis=-1) / det
            tt = np.sum(q * edge2[None], axis=-1) / det
        hit = (np.abs(det) > 1e-12) & (uu >= 0) & (vv >= 0) & (uu + vv <= 1) & (tt > 1e-9)
        t[chunk], u[chunk], v[chunk] = np.where(hit, tt, np.inf), uu, vv
    return t, u, v


def outward_normals(mesh: Mesh) -> np.ndarray:
    """Each face's normal (F, 3), its winding's turned to agree with its corners' normals."""
    corners = mesh.vertices[mesh.faces].astype(float)
    winding = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    along = np.sum(winding * vertex_normals(mesh)[mesh.faces].sum(axis=1), axis=-1)
    return np.where((along >= 0)[:, None], winding, -winding)


def csg_holds(solid: Csg, held: list[np.ndarray]) -> np.ndarray:
    """Whether the solid holds points, from whether each of its leaves (solid.leaves(), in
    order) holds them."""
    within, first = [], 0
    for operand in solid.operands:
        count = len(operand.leaves()) if isinstance(operand, Csg) else 1
        part = held[first:first + count]
        within.append(csg_holds(operand, part) if isinstance(operand, Csg) else part[0])
        first += count
    if solid.operation == "union":
        return np.logical_or.reduce(within)
    if solid.operation == "intersect":
        return np.logical_and.reduce(within)
    return within[0] & ~np.logical_or.reduce(within[1:])


def csg_first_surfaces(origins: np.ndarray, directions: np.ndarray, meshes: Sequence[Mesh],
                       solids: Sequence[Csg], reach: np.ndarray | float = np.inf
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The nearest surface on each ray before `reach` of the scene's meshes, CSG solids by
    Rayshade's rule (csg.c): (t, object, face, (u, v), outward), object -1 where none;
    outward -1 where the object's normal points into its solid. A leaf (an operand that is
    not a solid: one object or a list) holds a point where its next hit on the ray goes out of
    it (against that face's normal); a hit is the solid's surface where the solid, its other
    leaves as they are there, holds the points on one side of the leaf and not on the other.
    Found by every crossing of every triangle, sorted, and walked from the far end back."""
    count = len(origins)
    best = np.full(count, np.inf)
    owner = np.full(count, -1)
    face = np.zeros(count, int)
    weights = np.zeros((count, 2))
    outward = np.ones(count)
    rows = np.arange(count)
    in_solid = {index for solid in solids for index in solid.objects()}
    for index, mesh in enumerate(meshes):
        if index in in_solid:
            continue
        t, u, v = ray_crossings(origins, directions, mesh.vertices[mesh.faces].astype(float))
        nearest = np.argmin(t, axis=1)
        distance = t[rows, nearest]
        better = distance < np.minimum(best, reach)
        best[better], owner[better], face[better] = distance[better], index, nearest[better]
        weights[better] = np.stack([u, v], -1)[rows, nearest][better]
    for solid in solids:
        columns = []   # per object: t, u, v, leaf, object, face, entering
        for leaf, objects in enumerate(solid.leaves()):
            for index in objects:
                mesh = meshes[index]
                t, u, v = ray_crossings(origins, directions,
                                        mesh.vertices[mesh.faces].astype(float))
                entering = directions @ outward_normals(mesh).T < 0
                shape = t.shape
                columns.append((t, u, v, np.full(shape, leaf), np.full(shape, index),
                                np.broadcast_to(np.arange(shape[1]), shape), entering))
        t, u, v, leaf, obj, faces, entering = (np.concatenate(parts, axis=1)
                                               for parts in zip(*columns))
        order = np.argsort(t, axis=1)
        kept = max(1, int(np.isfinite(t).sum(axis=1).max()))
        t, u, v, leaf, obj, faces, entering = (np.take_along_axis(a, order[:, :kept], 1)
                                               for a in (t, u, v, leaf, obj, faces, entering))
        held = [np.zeros(count, bool) for _ in solid.leaves()]
        for column in reversed(range(kept)):
            live = np.isfinite(t[:, column])
            mine = leaf[:, column]
            with_it = csg_holds(solid, [h | (mine == k) for k, h in enumerate(held)])
            without = csg_holds(solid, [h & (mine != k) for k, h in enumerate(held)])
            surface = live & (with_it != without) & (t[:, column] < np.minimum(best, reach))
            # (walked from the far end: a nearer surface replaces a farther one)
            best[surface], owner[surface] = t[surface, column], obj[surface, column]
            face[surface] = faces[surface, column]
            weights[surface] = np.stack([u[:, column], v[:, column]], -1)[surface]
            outward[surface] = np.where(with_it, 1.0, -1.0)[surface]
            for k in range(len(held)):
                here = live & (mine == k)
                held[k] = np.where(here, ~entering[:, column], held[k])
    return best, owner, face, weights, outward
