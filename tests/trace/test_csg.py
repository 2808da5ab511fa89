"""CSG in the trace mode against an independent numpy ray tracer (tests/traced.py's
csg_first_surfaces): every crossing of every object's triangles on each ray, found by testing
them all, walked from the far end back by Rayshade's rule, and against Rayshade 4.0's own
pictures. The device finds the same surface by each operand's next hit through its own tree
and counts in each of the solid's operations."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from reference import same_within, smooth_pixels, traced_like_rayshade
from traced import csg_first_surfaces, csg_holds

from wgshade import Camera, Csg, InputError, Light, Material, Mesh, Object, Scene
from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.geometry.mesh import vertex_normals
from wgshade.geometry.primitives import box, cylinder, disc, icosphere
from wgshade.model.illumination import illuminate, normalise, to_pixels, view_vectors
from wgshade.trace.scene import solid_program

RED = Material(ambient=(0.1, 0.03, 0.02), diffuse=(0.7, 0.2, 0.15), specular=(0.4, 0.4, 0.4),
               specpow=20.0)
BLUE = Material(ambient=(0.02, 0.03, 0.1), diffuse=(0.2, 0.3, 0.8), specular=(0.5, 0.5, 0.5),
                specpow=40.0)
GREEN = Material(ambient=(0.02, 0.1, 0.03), diffuse=(0.2, 0.7, 0.3))
FLOOR = Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.7, 0.7))


def rod(axis: int, centre: tuple[float, ...], radius: float, length: float,
        material: Material) -> Object:
    """A closed cylinder, one mesh: Rayshade's is an open tube, whose inside a ray leaving
    through an open end cannot tell (Rayshade advises against CSG of such objects)."""
    parts = rod_parts(axis, centre, radius, length)
    offsets = np.cumsum([0] + [len(part.vertices) for part in parts[:-1]])
    mesh = Mesh(np.concatenate([part.vertices for part in parts]),
                np.concatenate([part.faces + offset for part, offset in zip(parts, offsets)]),
                np.concatenate([vertex_normals(part) for part in parts]))
    return Object(mesh, material)


def rod_parts(axis: int, centre: tuple[float, ...], radius: float, length: float
              ) -> list[Mesh]:
    """An open tube along a coordinate axis and the two discs that close it."""
    base, apex = np.array(centre, float), np.array(centre, float)
    base[axis] -= length / 2
    apex[axis] += length / 2
    return [cylinder(radius, base, apex, 48), disc(radius, base, base - apex, 48),
            disc(radius, apex, apex - base, 48)]


def classic_solid() -> tuple[list[Object], Csg]:
    """The textbook CSG figure: (cube ∩ ball) less two rods, objects 0 to 3."""
    shapes = [Object(box(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 2.0])), RED),
              Object(icosphere(3, 1.3, (0.0, 0.0, 1.0)), BLUE),
              rod(0, (0.0, 0.0, 1.0), 0.55, 3.0, GREEN),
              rod(1, (0.0, 0.0, 1.0), 0.55, 3.0, GREEN)]
    return shapes, Csg("difference", (Csg("intersect", (0, 1)), Csg("union", (2, 3))))


def first_surfaces(origins: np.ndarray, directions: np.ndarray, shapes: list[Object],
                   solids: list[Csg], reach: np.ndarray | float = np.inf
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return csg_first_surfaces(origins, directions, [shape.mesh for shape in shapes], solids,
                              reach)


def csg_reference(scene: Scene, shapes: list[Object]) -> tuple[np.ndarray, np.ndarray]:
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
        mesh = shape.mesh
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
                                    shape.material, scene.lights, scene.ambient,
                                    scene.options.specular, scene.options.power,
                                    visibility=[v[mine] for v in visible])
    expected[~hit] = scene.background
    shape2d = (camera.height, camera.width)
    keep = same_within((owner * 2 + (outward > 0)).reshape(shape2d))
    for v in visible:
        keep &= same_within(v.reshape(shape2d).astype(int))
    return to_pixels(expected.reshape(shape2d + (3,))), keep


def classic_scene(size: int = 96) -> tuple[Scene, list[Object]]:
    shapes, solid = classic_solid()
    shapes.append(Object(box(np.array([-3.0, -3.0, -0.1]), np.array([3.0, 3.0, 0.0])), FLOOR))
    scene = Scene(objects=shapes,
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
    shapes = [Object(box(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 2.0])), RED),
              Object(icosphere(3, 1.1, (0.4, -0.6, 1.5)), BLUE)]
    scene = Scene(objects=shapes,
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
        Csg("difference", (0, (1, 2))),   # each placing its own solid; a list one operand
        Csg("difference", (3, (4, 5))),
        Csg("intersect", (6, Csg("union", (7, 8))))]
    assert np.allclose(scene.objects[0].mesh.vertices.mean(axis=0), (-2, 0, 1))
    assert np.allclose(scene.objects[3].mesh.vertices.mean(axis=0), (2, 0, 1))
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parse_scene(text, mode="trace")   # nothing to warn of there


@pytest.mark.parametrize("body, message", [
    ("difference sphere 1 0 0 0 end", r"<scene>:1:1: CSG 'difference' needs at least two"),
    ("union " + "intersect sphere 1 0 0 0 sphere 1 0 0 1 end " * 64 + "end",
     r"<scene>:1:1: CSG 'union' of 65 operations \(nested ones of one kind merged\); at most "
     r"64"),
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
    with pytest.raises(InputError, match="a CSG operand's list holds objects' indices"):
        Csg("union", (0, ()))
    deep = Csg("union", tuple(Csg("intersect", (2 * k, 2 * k + 1)) for k in range(64)))
    with pytest.raises(InputError, match="of 65 operations"):
        Scene(objects=[ball] * 128, solids=[deep])


def program_holds(solid: Csg, held: list[bool]) -> bool:
    """Whether the solid holds a point, from solid_program's words as solids.wgsl reads them:
    each leaf that holds the point adds its weight to its operation's count, and each
    operation that then holds it to its parent's."""
    leaves, words = solid_program(solid)
    operations = words.reshape(-1, 2)
    counts = [0] * len(operations)

    def holds(operation: int) -> bool:
        low, high = operations[operation, 1] & 0xFFFF, operations[operation, 1] >> 16
        return bool(low <= counts[operation] <= high)

    # (the deepest operations first: each is numbered after its parent)
    for leaf, link in enumerate(leaves):
        if held[leaf]:
            counts[link & 0xFFFF] += link >> 16
    for operation in reversed(range(1, len(operations))):
        link = operations[operation, 0]
        counts[link & 0xFFFF] += (link >> 16) * holds(operation)
    return holds(0)


@pytest.mark.parametrize("solid", [
    Csg("difference", (0, Csg("union", (1, 2)))),
    Csg("intersect", (Csg("difference", (Csg("difference", (0, 1)), 2)), (3, 4), 5)),
    Csg("union", (Csg("intersect", (0, Csg("union", (1, 2)))),
                  Csg("difference", (3, Csg("intersect", (4, 5)), Csg("union", (6, 7)))))),
])
def test_programs_hold_what_their_solids_hold(solid):
    """solid_program's counts, nested operations of one kind merged, against the solid's own
    operations, for every way its leaves may hold a point or not."""
    leaves = len(solid.leaves())
    for state in range(1 << leaves):
        held = [bool(state >> k & 1) for k in range(leaves)]
        expected = csg_holds(solid, [np.array(h) for h in held])
        assert program_holds(solid, held) == expected, (state, held)
    assert solid.merged().leaves() == solid.leaves()


def test_nested_operations_of_one_kind_merge():
    solid = Csg("difference", (Csg("difference", (0, 1)), Csg("union", (2, Csg("union", (3,
                                                                                     4)))),
                               Csg("intersect", (5, 6))))
    assert solid.merged() == Csg("difference", (0, 1, 2, 3, 4, Csg("intersect", (5, 6))))
    assert solid.operation_count() == 5 and solid.merged().operation_count() == 2


def test_a_list_is_one_operand_of_its_parts(renderer):
    """A box less a list of an open tube and the two discs that close it, drilled through the
    box (Rayshade's documentation builds its solids so): one bore, seen through to the floor,
    as the numpy ray tracer has it. Each disc is one part of the operand, not an operand of
    its own (crossing one would leave the ray inside it for good: a hole beside the bore)."""
    parts = rod_parts(2, (0.2, -0.1, 1.0), 0.5, 3.0)
    objects = [Object(box(np.array([-1.0, -1.0, 0.0]), np.array([1.0, 1.0, 2.0])), RED)]
    objects += [Object(part, GREEN) for part in parts]
    objects.append(Object(box(np.array([-3.0, -3.0, -0.1]), np.array([3.0, 3.0, 0.0])), FLOOR))
    scene = Scene(objects=objects, lights=[Light.point((2.0, -3.0, 6.0))],
                  camera=Camera(eye=(0.6, -1.4, 7.0), look=(0.1, 0.0, 0.8), fov=36.0,
                                width=80, height=64),
                  background=(0.1, 0.2, 0.3), solids=[Csg("difference", (0, (1, 2, 3)))])
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = csg_reference(scene, objects)
    off = np.abs(traced - expected.astype(int)).max(axis=-1)
    assert keep.sum() > 2000 and off[keep].max() <= 1, off[keep].max()
    # the bore: the floor seen through the box's top, and only there
    origin, directions = scene.camera.pixel_rays()
    directions = directions.reshape(-1, 3).astype(float)
    origins = np.broadcast_to(origin, directions.shape).astype(float)
    owner = first_surfaces(origins, directions, objects, scene.solids)[1]
    top = csg_first_surfaces(origins, directions, [objects[0].mesh], [])[0]
    through = (owner == 4) & np.isfinite(top)
    assert through.sum() > 20
    # each disc an operand of its own: a hole where a ray leaves through the tube's wall
    apart = replace(scene, solids=[Csg("difference", (0, Csg("union", (1, 2, 3))))])
    assert (np.abs(renderer.render(apart, mode="trace")[..., :3].astype(int) - traced)
            .max(axis=-1) > 20).sum() > 50


def test_many_operands_past_what_one_walk_holds(renderer):
    """A rod less 40 overlapping balls strung along it, seen down its length: eye rays meet
    the boxes of far more operands than solids.wgsl keeps at once (the farthest left out and
    asked again from where the ray has come to) and run inside the balls far past the first
    16, and the numpy ray tracer's picture."""
    balls = [Object(icosphere(2, 0.42, (0.35 * k, 0.0, 0.0)), BLUE) for k in range(40)]
    objects = [Object(box(np.array([-0.2, -0.5, -0.5]), np.array([14.0, 0.5, 0.5])), RED)]
    objects += balls
    scene = Scene(objects=objects, lights=[Light.directional((-1.0, -0.4, 0.8))],
                  camera=Camera(eye=(-3.0, 0.02, 0.01), look=(14.0, 0.0, 0.0), fov=8.0,
                                width=64, height=48),
                  background=(0.1, 0.2, 0.3),
                  solids=[Csg("difference", (0, *range(1, 41)))])
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = csg_reference(scene, objects)
    off = np.abs(traced - expected.astype(int)).max(axis=-1)
    assert keep.sum() > 100 and off[keep].max() <= 1, (keep.sum(), off[keep].max())


@pytest.mark.parametrize("name, smooth_share", [("csg_list", 0.8), ("csg_many", 0.5)])
def test_csg_of_lists_and_of_100_objects_match_rayshades_own_pictures(renderer, name,
                                                                       smooth_share):
    """tests/rayshade/csg_list.png and csg_many.png, Rayshade 4.0's pictures (ray -S 1 -j) of
    a box drilled by a list of a tube and two discs, a cone closed by discs cut by a ball and
    a union of two lists, and of a slab less a union of 100 balls, against the trace mode's
    (the principal point moved a pixel): within 8 levels but for 0.5% of the pixels, and
    within a level away from edges."""
    traced, rayshade = traced_like_rayshade(renderer, name)
    off = np.abs(traced - rayshade).max(axis=-1)
    smooth = smooth_pixels(rayshade, 12)
    assert smooth.mean() > smooth_share
    assert (off > 8).mean() < 0.005, (off > 8).mean()
    assert off[smooth].max() <= 1, off[smooth].max()
    # what the lists change: each part an operand of its own draws another picture
    apart = traced_like_rayshade(renderer, name, lambda scene: replace(scene, solids=[
        list_apart(solid) for solid in scene.solids]))[0]
    assert (np.abs(apart - rayshade).max(axis=-1) > 8).mean() > 0.01 or name == "csg_many"


def list_apart(solid: Csg) -> Csg:
    """The solid with each list operand made the union of its parts (the rule before)."""
    return Csg(solid.operation, tuple(
        list_apart(operand) if isinstance(operand, Csg) else
        Csg("union", operand) if isinstance(operand, tuple) else operand
        for operand in solid.operands))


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
