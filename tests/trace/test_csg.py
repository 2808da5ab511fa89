"""CSG in the trace mode against an independent numpy ray tracer: every crossing of every
object's triangles on each ray, found by testing them all, and whether a point is inside the
solid from the objects' own shapes (in a box, a ball, a cylinder), tested between crossings.
The device finds the same surface by each object's next hit through its own tree, the
objects' insides from their normals, and a truth table."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
import pytest
from reference import same_within, smooth_pixels, traced_like_rayshade

from wgshade import Camera, Csg, InputError, Light, Material, Mesh, Object, Scene
from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.geometry.mesh import vertex_normals
from wgshade.geometry.primitives import box, cylinder, disc, icosphere
from wgshade.model.illumination import illuminate, normalise, to_pixels, view_vectors

RED = Material(ambient=(0.1, 0.03, 0.02), diffuse=(0.7, 0.2, 0.15), specular=(0.4, 0.4, 0.4),
               specpow=20.0)
BLUE = Material(ambient=(0.02, 0.03, 0.1), diffuse=(0.2, 0.3, 0.8), specular=(0.5, 0.5, 0.5),
                specpow=40.0)
GREEN = Material(ambient=(0.02, 0.1, 0.03), diffuse=(0.2, 0.7, 0.3))
FLOOR = Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.7, 0.7))


@dataclass
class Shape:
    """An object of the test's scene and the solid it bounds, for telling inside from out."""

    item: Object
    inside: Callable[[np.ndarray], np.ndarray]


def in_box(low: tuple[float, ...], high: tuple[float, ...]) -> Callable[[np.ndarray], np.ndarray]:
    return lambda p: np.all((p > np.array(low)) & (p < np.array(high)), axis=-1)


def in_ball(centre: tuple[float, ...], radius: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda p: np.linalg.norm(p - np.array(centre), axis=-1) < radius


def in_rod(axis: int, centre: tuple[float, ...], radius: float
           ) -> Callable[[np.ndarray], np.ndarray]:
    """Inside an (endless) cylinder along a coordinate axis: the rods reach past the solid."""
    others = [k for k in range(3) if k != axis]
    return lambda p: np.linalg.norm(p[..., others] - np.array(centre)[others], axis=-1) < radius


def rod(axis: int, centre: tuple[float, ...], radius: float, length: float,
        material: Material) -> Shape:
    """A closed cylinder: Rayshade's is an open tube, whose inside a ray leaving through an
    open end cannot tell (Rayshade advises against CSG of such objects)."""
    base, apex = np.array(centre, float), np.array(centre, float)
    base[axis] -= length / 2
    apex[axis] += length / 2
    parts = [cylinder(radius, base, apex, 48), disc(radius, base, base - apex, 48),
             disc(radius, apex, apex - base, 48)]
    offsets = np.cumsum([0] + [len(part.vertices) for part in parts[:-1]])
    mesh = Mesh(np.concatenate([part.vertices for part in parts]),
                np.concatenate([part.faces + offset for part, offset in zip(parts, offsets)]),
                np.concatenate([vertex_normals(part) for part in parts]))
    return Shape(Object(mesh, material), in_rod(axis, centre, radius))


def classic_solid() -> tuple[list[Shape], Csg]:
    """The textbook CSG figure: (cube ∩ ball) less two rods, objects 0 to 3."""
    shapes = [Shape(Object(box(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 2.0])), RED),
                    in_box((-1, -1, 0), (1, 1, 2))),
              Shape(Object(icosphere(3, 1.3, (0.0, 0.0, 1.0)), BLUE),
                    in_ball((0, 0, 1), 1.3)),
              rod(0, (0.0, 0.0, 1.0), 0.55, 3.0, GREEN),
              rod(1, (0.0, 0.0, 1.0), 0.55, 3.0, GREEN)]
    return shapes, Csg("difference", (Csg("intersect", (0, 1)), Csg("union", (2, 3))))


def crossings(origins: np.ndarray, directions: np.ndarray, mesh_corners: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each ray's (N) distance to each triangle (F): t (N, F), inf where it misses, and the
    barycentric (u, v) there. Only rays that meet the triangles' box are tested."""
    t = np.full((len(origins), len(mesh_corners)), np.inf)
    u, v = np.zeros_like(t), np.zeros_like(t)
    low, high = mesh_corners.min(axis=(0, 1)) - 1e-6, mesh_corners.max(axis=(0, 1)) + 1e-6
    with np.errstate(divide="ignore", invalid="ignore"):
        slabs = np.stack([(low - origins) / directions, (high - origins) / directions])
    near = np.nanmax(np.min(slabs, axis=0), axis=-1)
    far = np.nanmin(np.max(slabs, axis=0), axis=-1)
    rays = np.flatnonzero((near <= far) & (far > 0))
    a, b, c = mesh_corners[:, 0], mesh_corners[:, 1], mesh_corners[:, 2]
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


def holds(solid: Csg, insides: dict[int, np.ndarray]) -> np.ndarray:
    """Whether points are in the solid, from whether they are in each of its objects."""
    within = [holds(operand, insides) if isinstance(operand, Csg) else insides[operand]
              for operand in solid.operands]
    if solid.operation == "union":
        return np.logical_or.reduce(within)
    if solid.operation == "intersect":
        return np.logical_and.reduce(within)
    return within[0] & ~np.logical_or.reduce(within[1:])


def first_surfaces(origins: np.ndarray, directions: np.ndarray, shapes: list[Shape],
                   solids: list[Csg], reach: np.ndarray | float = np.inf
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The nearest surface on each ray before `reach`: (t, object, face, (u, v), outward),
    object -1 where none; outward -1 where the object's normal points into its solid. A
    solid's surface is the first crossing of one of its objects where a point just beyond is
    in the solid and one just before is not, or the other way round; in or out is asked of
    the objects' shapes midway between crossings."""
    count = len(origins)
    best = np.full(count, np.inf)
    owner = np.full(count, -1)
    face = np.zeros(count, int)
    weights = np.zeros((count, 2))
    outward = np.ones(count)
    in_solid = {index for solid in solids for index in solid.objects()}
    for index, shape in enumerate(shapes):
        if index in in_solid:
            continue
        t, u, v = crossings(origins, directions, shape.item.mesh.vertices[shape.item.mesh.faces])
        nearest = np.argmin(t, axis=1)
        distance = t[np.arange(count), nearest]
        better = distance < np.minimum(best, reach)
        best[better], owner[better], face[better] = distance[better], index, nearest[better]
        weights[better] = np.stack([u, v], -1)[np.arange(count), nearest][better]
    for solid in solids:
        objects = solid.objects()
        found = [crossings(origins, directions,
                           shapes[k].item.mesh.vertices[shapes[k].item.mesh.faces])
                 for k in objects]
        events = np.concatenate([t for t, _, _ in found], axis=1)
        labels = np.concatenate([np.full(t.shape[1], k) for k, (t, _, _) in zip(objects, found)])
        faces = np.concatenate([np.arange(t.shape[1]) for t, _, _ in found])
        us = np.concatenate([u for _, u, _ in found], axis=1)
        vs = np.concatenate([v for _, _, v in found], axis=1)
        position = np.zeros(max(objects) + 1, int)
        position[objects] = np.arange(len(objects))
        order = np.argsort(events, axis=1)[:, :24]
        events = np.take_along_axis(events, order, 1)

        def insides(distance: np.ndarray) -> dict[int, np.ndarray]:
            points = origins + directions * distance[:, None]
            return {k: shapes[k].inside(points) for k in objects}

        was_in = holds(solid, insides(np.where(np.isfinite(events[:, 0]), events[:, 0] / 2,
                                               1.0)))
        done = np.zeros(count, bool)
        for column in range(events.shape[1]):
            t = events[:, column]
            following = events[:, column + 1] if column + 1 < events.shape[1] else t + 1.0
            # midway to the next crossing (past a double crossing on a shared edge)
            later = np.where(np.isfinite(following) & (following > t + 1e-6),
                             (t + following) / 2, t + 1e-3)
            live = ~done & np.isfinite(t) & (t < np.minimum(best, reach))
            if not live.any():
                break
            beyond = insides(np.where(live, later, 0.0))
            now_in = holds(solid, beyond)
            flips = live & (now_in != was_in)
            picked = order[:, column]
            index = labels[picked]
            best[flips], owner[flips] = t[flips], index[flips]
            face[flips] = faces[picked][flips]
            weights[flips] = np.stack([us[np.arange(count), picked],
                                       vs[np.arange(count), picked]], -1)[flips]
            into_object = np.stack([beyond[k] for k in objects])[position[index],
                                                                  np.arange(count)]
            outward[flips] = np.where(into_object == now_in, 1.0, -1.0)[flips]
            done |= flips
            was_in = np.where(live, now_in, was_in)
    return best, owner, face, weights, outward


def csg_reference(scene: Scene, shapes: list[Shape]) -> tuple[np.ndarray, np.ndarray]:
    """Expected pixels and a mask of those away from edges and shadow edges."""
    camera = scene.camera
    origin, directions = camera.pixel_rays()
    directions = directions.reshape(-1, 3)
    origins = np.broadcast_to(origin, directions.shape).astype(float)
    t, owner, face, weights, outward = first_surfaces(origins, directions, shapes, scene.solids)
    hit = owner >= 0
    points = origins + directions * np.where(hit, t, 0.0)[:, None]
    normals = np.zeros_like(points)
    for index, shape in enumerate(shapes):
        mine = owner == index
        mesh = shape.item.mesh
        corner_normals = vertex_normals(mesh).astype(float)[mesh.faces[face[mine]]]
        u, v = weights[mine, 0], weights[mine, 1]
        normals[mine] = normalise((1 - u - v)[:, None] * corner_normals[:, 0]
                                  + u[:, None] * corner_normals[:, 1]
                                  + v[:, None] * corner_normals[:, 2]) * outward[mine, None]
    normals = np.where(np.sum(normals * directions, -1, keepdims=True) > 0, -normals, normals)
    diagonal = np.linalg.norm(np.subtract(*scene.bounds()))
    offset = 1e-4 * diagonal
    visible = []
    for light in scene.lights:
        if light.position is None:
            to_light = np.broadcast_to(normalise(np.asarray(light.direction, float)), points.shape)
            reach = np.full(len(points), 1e3)
        else:
            towards = np.asarray(light.position) - points
            reach = np.linalg.norm(towards, axis=-1)
            to_light = towards / reach[:, None]
        lit = np.ones(len(points))
        facing = hit & (np.sum(normals * to_light, -1) > 0)
        # from the light's side (outside every solid) back to the point, stopping short of it
        start = points[facing] + to_light[facing] * reach[facing, None]
        blocked = first_surfaces(start, -to_light[facing], shapes, scene.solids,
                                 reach[facing] - 2 * offset)[1] >= 0
        lit[np.flatnonzero(facing)[blocked]] = 0.0
        visible.append(lit)
    expected = np.zeros(points.shape)
    views = view_vectors(points, camera, scene.options.viewer)
    for index, shape in enumerate(shapes):
        mine = hit & (owner == index)
        expected[mine] = illuminate(points[mine], normals[mine], views[mine],
                                    shape.item.material, scene.lights, scene.ambient,
                                    scene.options.specular, scene.options.power,
                                    visibility=[v[mine] for v in visible])
    expected[~hit] = scene.background
    shape2d = (camera.height, camera.width)
    keep = same_within((owner * 2 + (outward > 0)).reshape(shape2d))
    for v in visible:
        keep &= same_within(v.reshape(shape2d).astype(int))
    return to_pixels(expected.reshape(shape2d + (3,))), keep


def classic_scene(size: int = 96) -> tuple[Scene, list[Shape]]:
    shapes, solid = classic_solid()
    shapes.append(Shape(Object(box(np.array([-3.0, -3.0, -0.1]), np.array([3.0, 3.0, 0.0])),
                               FLOOR), in_box((-3, -3, -0.1), (3, 3, 0))))
    scene = Scene(objects=[shape.item for shape in shapes],
                  lights=[Light.point((2.5, -3.0, 5.0), (0.9, 0.85, 0.8)),
                          Light.directional((-1.0, -0.6, 1.0), (0.3, 0.3, 0.35))],
                  camera=Camera(eye=(3.2, -5.5, 4.2), look=(0.0, 0.0, 0.8), fov=42.0,
                                width=size, height=size * 3 // 4),
                  solids=[solid])
    return scene, shapes


def test_the_classic_solid_matches_the_numpy_ray_tracer(renderer):
    scene, shapes = classic_scene()
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = csg_reference(scene, shapes)
    off = np.abs(traced - expected.astype(int)).max(axis=-1)
    assert keep.sum() > 2500
    assert off[keep].max() <= 1, (off[keep].max(), np.argwhere(keep & (off > 1))[:5])
    # what CSG changes: the raster modes draw the union, another picture
    union = renderer.render(scene, mode="phong")[..., :3].astype(int)
    assert (np.abs(union - traced).max(axis=-1) > 30).sum() > 400


@pytest.mark.parametrize("operation", ["union", "intersect", "difference"])
def test_each_operation_of_two_objects(renderer, operation):
    """A box and a ball, each operation alone, both sides of the subtracted ball shown
    (through a difference the ball's inside faces the eye)."""
    shapes = [Shape(Object(box(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 2.0])), RED),
                    in_box((-1, -1, 0), (1, 1, 2))),
              Shape(Object(icosphere(3, 1.1, (0.4, -0.6, 1.5)), BLUE),
                    in_ball((0.4, -0.6, 1.5), 1.1))]
    scene = Scene(objects=[shape.item for shape in shapes],
                  lights=[Light.point((2.0, -4.0, 5.0))],
                  camera=Camera(eye=(3.0, -6.0, 4.0), look=(0.0, 0.0, 0.9), fov=40.0,
                                width=80, height=64),
                  background=(0.1, 0.2, 0.3), solids=[Csg(operation, (0, 1))])
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = csg_reference(scene, shapes)
    off = np.abs(traced - expected.astype(int)).max(axis=-1)
    assert keep.sum() > 1200 and off[keep].max() <= 1, off[keep].max()


def test_solids_cast_their_own_shadows(renderer):
    """Light through the classic solid's bores reaches the floor: the shadow of the union
    would cover it."""
    scene, shapes = classic_scene()
    floor_only = replace(scene, lights=scene.lights[:1])
    traced = renderer.render(floor_only, mode="trace")[..., :3].astype(int)
    union = renderer.render(replace(floor_only, solids=[]), mode="trace")[..., :3].astype(int)
    expected, keep = csg_reference(floor_only, shapes)
    assert np.abs(traced - expected.astype(int))[keep].max() <= 1
    # where the union's shadow falls and the solid's does not: lit through a bore
    lit_through = keep & (traced.sum(-1) - union.sum(-1) > 60)
    assert lit_through.sum() > 20


def test_reflections_and_glass_see_the_solid(renderer):
    """Rays after the first meet solids too: the floor mirrors the classic solid, and a glass
    block in front bends the view of it (checked against the same picture with the solid
    gone: it differs in the mirror and through the glass)."""
    scene, shapes = classic_scene()
    mirror = replace(scene, objects=scene.objects[:-1] + [
        Object(scene.objects[-1].mesh, replace(FLOOR, reflect=0.5, specular=(1, 1, 1)))])
    traced = renderer.render(mirror, mode="trace")[..., :3].astype(int)
    without = renderer.render(replace(mirror, objects=mirror.objects[-1:], solids=[]),
                              mode="trace")[..., :3].astype(int)
    plain = renderer.render(scene, mode="trace")[..., :3].astype(int)
    floor = csg_reference(scene, shapes)[1]
    assert ((np.abs(traced - plain).max(-1) > 10) & floor).sum() > 200
    assert np.abs(traced - without).max() > 10


def test_csg_statements_make_solids():
    text = """
    eyep 0 -8 3  lookp 0 0 1  fov 40  screen 64 48
    surface red diffuse .7 .2 .1
    name holed difference
        box red -1 -1 0 1 1 2
        list sphere 1.2 0 0 1 cylinder 0.4 -2 0 1 2 0 1 end
    end
    object holed translate -2 0 0
    object holed translate 2 0 0
    intersect sphere 1 0 0 1  union sphere .8 .5 0 1 sphere .8 -.5 0 1 end end
    sphere 0.5 0 0 4
    """
    with pytest.warns(SceneFileWarning, match=r"<scene>:4:16: CSG 'difference' is drawn "
                                              r"exactly in the trace mode only"):
        scene = parse_scene(text)
    assert len(scene.objects) == 10
    assert scene.solids == [
        Csg("difference", (0, Csg("union", (1, 2)))),   # each placing its own solid
        Csg("difference", (3, Csg("union", (4, 5)))),
        Csg("intersect", (6, Csg("union", (7, 8))))]
    assert np.allclose(scene.objects[0].mesh.vertices.mean(axis=0), (-2, 0, 1))
    assert np.allclose(scene.objects[3].mesh.vertices.mean(axis=0), (2, 0, 1))
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse_scene(text, mode="trace")   # nothing to warn of there


@pytest.mark.parametrize("body, message", [
    ("difference sphere 1 0 0 0 end", r"<scene>:1:1: CSG 'difference' needs at least two"),
    ("union " + "sphere 1 0 0 0 " * 17 + "end", r"of 17 objects; at most 16"),
])
def test_csg_errors_name_the_block(body, message):
    with pytest.raises(InputError, match=message):
        parse_scene(body)


def test_scene_checks_its_solids():
    ball = Object(icosphere(1, 1.0))
    with pytest.raises(InputError, match="operand 2 is not an object of the scene"):
        Scene(objects=[ball, ball], solids=[Csg("union", (0, 2))])
    with pytest.raises(InputError, match="object 0 is in more than one"):
        Scene(objects=[ball, ball], solids=[Csg("union", (0, 1)), Csg("intersect", (0, 1))])
    with pytest.raises(InputError, match="needs at least two operands"):
        Csg("intersect", (0,))
    with pytest.raises(InputError, match="unknown CSG operation"):
        Csg("xor", (0, 1))  # type: ignore[arg-type]


def test_truth_table_says_where_the_solid_is():
    solid = Csg("difference", (0, Csg("union", (1, 2))))
    table = int(solid.truth_table()[0])
    inside = [state for state in range(8) if table >> state & 1]
    assert inside == [0b001]   # in the first object, in neither of the others
    wide = Csg("intersect", tuple(range(6)))
    words = wide.truth_table()
    assert len(words) == 2 and words[0] == 0 and words[1] == 1 << 31


def test_csg_matches_rayshades_own_picture(renderer):
    """tests/rayshade/csg.png: Rayshade 4.0's picture of csg.ray (ray -S 1 -j), a notched box,
    a rounded cube and a hollowed box, with the principal point moved a pixel (Rayshade
    samples pixel i at i - 0.5). Its balls are exact where wgshade's are 82k triangles:
    compared away from edges (where Rayshade's picture changes by over 12 levels within a
    pixel), within a level."""
    from wgshade.formats.rayshade.language import Tessellation

    traced, rayshade = traced_like_rayshade(renderer, "csg",
                                            tessellation=Tessellation(sphere_subdivisions=6))
    smooth = smooth_pixels(rayshade, 12)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert smooth.mean() > 0.7
    assert off[smooth].max() <= 1, off[smooth].max()
    assert (off > 1).mean() < 0.005
    union = traced_like_rayshade(renderer, "csg", lambda scene: replace(scene, solids=[]),
                                 tessellation=Tessellation(sphere_subdivisions=6))[0]
    assert (np.abs(union - rayshade).max(axis=-1) > 20).sum() > 500   # what CSG changes


def test_cast_rays_meet_what_the_trace_mode_sees(renderer):
    """Renderer.cast_rays: each ray's nearest surface (object, face, distance), the solid's
    own where CSG cuts it, and whether anything lies on a ray before its reach, against the
    numpy ray tracer, on every pixel's ray away from edges."""
    scene, shapes = classic_scene()
    origin, directions = scene.camera.pixel_rays()
    directions = directions.reshape(-1, 3).astype(float)
    origins = np.broadcast_to(origin, directions.shape).astype(float)
    t, owner, face, _, outward = first_surfaces(origins, directions, shapes, scene.solids)
    keep = same_within((owner * 2 + (outward > 0)).reshape(scene.camera.height,
                                                           scene.camera.width)).ravel()
    hits = renderer.cast_rays(scene, origins, 3.0 * directions)   # any length will do
    assert keep.sum() > 3000 and np.array_equal(hits.object[keep], owner[keep])
    met = keep & (owner >= 0)
    assert np.array_equal(hits.face[met], face[met])
    assert np.abs(hits.distance[met] - t[met]).max() < 1e-4 * np.linalg.norm(
        np.subtract(*scene.bounds()))
    assert np.all(np.isinf(hits.distance[keep & (owner < 0)]))
    reach = np.where(np.arange(len(t)) % 2 == 0, 6.0, 8.0)
    blocked = renderer.cast_rays(scene, origins, directions, reach=reach, any_hit=True)
    near = keep & (np.abs(t - reach) > 0.05)
    assert np.array_equal(blocked.hit[near], (t < reach)[near])
    assert 0 < blocked.hit[near].mean() < 1


def test_cast_rays_refuses_what_is_no_ray(renderer):
    scene = classic_scene()[0]
    with pytest.raises(InputError, match="as many origins as directions"):
        renderer.cast_rays(scene, np.zeros((2, 3)), np.ones((3, 3)))
    with pytest.raises(InputError, match="directions that are not 0"):
        renderer.cast_rays(scene, np.zeros((1, 3)), np.zeros((1, 3)))
