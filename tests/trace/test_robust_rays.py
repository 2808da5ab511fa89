"""Rays that the hierarchy's walk used to lose: along a box's plane (an origin on a mesh's edge
or vertex, a direction with zero components), and shadow rays through more transparent
surfaces than a fixed count."""

from __future__ import annotations

import numpy as np
from paths import RAYSHADE
from traced import nearest

from wgshade.geometry.primitives import box, icosphere
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene

GRID = 8   # quads a side
STACKED = 8   # slabs: 16 crossings, what a shadow ray gave up after


def grid_floor() -> Mesh:
    """An 8 x 8-quad floor over -1..1 at z = 0: its boxes' planes run along its grid lines."""
    ticks = np.linspace(-1.0, 1.0, GRID + 1)
    x, y = np.meshgrid(ticks, ticks, indexing="ij")
    vertices = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    quads = [[i * (GRID + 1) + j, (i + 1) * (GRID + 1) + j, (i + 1) * (GRID + 1) + j + 1,
              i * (GRID + 1) + j + 1] for i in range(GRID) for j in range(GRID)]
    return Mesh(vertices, np.zeros((0, 3), np.int64), quads=np.array(quads))


def test_rays_down_the_grid_lines_and_through_the_vertices_of_a_floor_hit_it(renderer):
    floor = grid_floor()
    scene = Scene([Object(floor)], [], Camera(eye=(0, -3, 2), look=(0, 0, 0)))
    along = np.linspace(-0.95, 0.95, 41)
    lines = [np.column_stack([np.full(41, x), along, np.ones(41)]) for x in (0.0, 0.25, -0.5)]
    inner = np.linspace(-1.0, 1.0, GRID + 1)[1:-1]
    vx, vy = np.meshgrid(inner, inner)
    vertices = np.column_stack([vx.ravel(), vy.ravel(), np.ones(vx.size)])
    origins = np.concatenate(lines + [vertices])
    down = np.broadcast_to([0.0, 0.0, -1.0], origins.shape)
    hits = renderer.cast_rays(scene, origins, down)
    assert hits.hit.all(), f"{(~hits.hit).sum()} of {len(origins)} rays missed the floor"
    np.testing.assert_allclose(hits.distance, 1.0, atol=1e-6)
    assert renderer.cast_rays(scene, origins, down, reach=2.0, any_hit=True).hit.all()
    # and the faces hit are faces the ray passes through (the nearest by brute force)
    expected, _, _ = nearest(origins, np.ascontiguousarray(down), floor.vertices, floor.faces)
    np.testing.assert_allclose(hits.distance, expected, atol=1e-6)


def test_an_axis_ray_from_a_box_plane_meets_the_sphere_in_front_of_it(renderer):
    """The ray's origin lies on the planes x = 0 and z = 0 of the sphere's boxes."""
    sphere = icosphere(3)
    scene = Scene([Object(sphere)], [], Camera(eye=(0, -3, 2), look=(0, 0, 0)))
    origins = np.array([[0.0, -5.0, 0.0], [0.0, 0.0, 5.0], [-5.0, 0.0, 0.0]])
    directions = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [1.0, 0.0, 0.0]])
    hits = renderer.cast_rays(scene, origins, directions)
    expected, _, _ = nearest(origins, directions, sphere.vertices, sphere.faces)
    assert np.all(np.isfinite(expected))
    np.testing.assert_allclose(hits.distance, expected, atol=1e-5)


def split_grid(corner: np.ndarray, across: np.ndarray, up: np.ndarray, count: int
               ) -> tuple[np.ndarray, Mesh, Mesh]:
    """A grid of count x count quads from `corner` along `across` and `up`, each cut by its
    diagonal into a lower and an upper triangle, as two meshes: every edge inside the grid
    lies between a lower triangle and an upper one (its vertices are returned first)."""
    i, j = np.meshgrid(np.arange(count + 1), np.arange(count + 1), indexing="ij")
    vertices = corner + i.reshape(-1, 1) * across + j.reshape(-1, 1) * up
    at = (np.arange(count)[:, None] * (count + 1) + np.arange(count)[None, :]).ravel()
    lower = np.column_stack([at, at + count + 1, at + 1])
    upper = np.column_stack([at + count + 1, at + count + 2, at + 1])
    return vertices, Mesh(vertices, lower), Mesh(vertices, upper)


def exactly_one_side(renderer, lower: Mesh, upper: Mesh, origins: np.ndarray,
                     directions: np.ndarray) -> np.ndarray:
    """Whether each ray meets exactly one of the two meshes (each a scene alone, both with
    the same extent, so the device sees the same corners)."""
    camera = Camera(eye=(0, -3, 2), look=(0, 0, 0))
    met = [renderer.cast_rays(Scene([Object(mesh)], [], camera), origins, directions).hit
           for mesh in (lower, upper)]
    return met[0] ^ met[1]


def test_rays_through_shared_edges_and_vertices_meet_exactly_one_triangle(renderer):
    """Woop, Benthin and Wald's watertight test: a ray through an edge two triangles share
    meets one of them, never neither and never both, from any direction; and so does one
    through a vertex that six share."""
    rng = np.random.default_rng(35)
    count = 6
    vertices, lower, upper = split_grid(np.array([-0.9, -1.1, -0.3]),
                                        np.array([0.31, 0.02, 0.07]),
                                        np.array([-0.03, 0.37, 0.11]), count)
    edges = np.concatenate([lower.faces[:, [0, 1]], lower.faces[:, [1, 2]],
                            lower.faces[:, [2, 0]]])
    grid = vertices.reshape(count + 1, count + 1, 3)
    border = np.zeros((count + 1, count + 1), bool)
    border[[0, -1], :] = border[:, [0, -1]] = True
    edges = edges[~(border.ravel()[edges[:, 0]] & border.ravel()[edges[:, 1]])]
    along = rng.uniform(0.05, 0.95, (len(edges), 1))
    on_edges = (1 - along) * vertices[edges[:, 0]] + along * vertices[edges[:, 1]]
    inner = grid[1:-1, 1:-1].reshape(-1, 3)
    targets = np.concatenate([on_edges, on_edges, inner, inner])
    directions = rng.normal(size=targets.shape)
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    origins = targets - 3.0 * directions
    one = exactly_one_side(renderer, lower, upper, origins, directions)
    assert one.all(), f"{(~one).sum()} of {len(one)} rays met neither or both sides"
    # and straight down onto a level grid, where the rays pass exactly through its edges
    _, lower, upper = split_grid(np.array([-1.0, -1.0, 0.0]), np.array([0.25, 0.0, 0.0]),
                                 np.array([0.0, 0.25, 0.0]), 8)
    ticks = np.linspace(-0.75, 0.75, 7)
    x, y = np.meshgrid(ticks, np.linspace(-0.9, 0.9, 37))
    lines = np.column_stack([x.ravel(), y.ravel()])
    x, y = np.meshgrid(ticks, ticks)
    points = np.concatenate([lines, lines[:, ::-1], np.column_stack([x.ravel(), y.ravel()]),
                             np.column_stack([ticks[1:], 0.25 - ticks[1:]])])   # (a diagonal)
    origins = np.column_stack([points, np.ones(len(points))])
    down = np.broadcast_to([0.0, 0.0, -1.0], origins.shape)
    one = exactly_one_side(renderer, lower, upper, origins, down)
    assert one.all(), f"{(~one).sum()} of {len(one)} rays met neither or both sides"


def stack_scene(slabs: int, lid: bool) -> Scene:
    """A floor lit by a point light straight above a stack of `slabs` transparent slabs (each
    a closed box: two crossings) under an opaque lid, all floating high over it; the floor under
    the stack is seen from low down, between the floor and the stack."""
    floor = Object(box(np.array([-4.0, -4.0, -0.1]), np.array([4.0, 4.0, 0.0])),
                   Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.8, 0.8, 0.8)))
    glass = Material(ambient=(0.0, 0.0, 0.0), diffuse=(0.0, 0.0, 0.0),
                     specular=(0.0, 0.0, 0.0), transp=0.95, index=1.0)
    objects = [floor]
    for k in range(slabs):
        bottom = 2.0 + 0.1 * k
        objects.append(Object(box(np.array([-1.0, -1.0, bottom]),
                                  np.array([1.0, 1.0, bottom + 0.05])), glass))
    if lid:
        top = 2.0 + 0.1 * STACKED   # (the same lid over any count of slabs)
        objects.append(Object(box(np.array([-1.0, -1.0, top]), np.array([1.0, 1.0, top + 0.05])),
                              Material(diffuse=(0.5, 0.2, 0.2))))
    return Scene(objects, [Light.point((0.0, 0.0, 6.0))],
                 Camera(eye=(0.0, -5.0, 0.8), look=(0.0, 0.0, 0.0), fov=40.0, width=96,
                        height=72), ambient=(1.0, 1.0, 1.0))


def test_a_shadow_ray_through_many_transparent_slabs_is_blocked_by_the_lid(renderer):
    """Under 8 slabs (16 crossings) and an opaque lid the floor is in the lid's shadow, as it is
    under the lid alone: the shadow ray goes on through every transparent surface."""
    stacked = renderer.render(stack_scene(STACKED, lid=True), mode="trace",
                              outputs=("colour", "object"))
    alone = renderer.render(stack_scene(0, lid=True), mode="trace", outputs=("colour", "object"))
    unlit = renderer.render(stack_scene(STACKED, lid=False), mode="trace")[..., :3].astype(int)
    bare = renderer.render(stack_scene(0, lid=False), mode="trace")[..., :3].astype(int)
    on_floor = (stacked["object"] == 0) & (alone["object"] == 0)
    lid_shadow = (bare - alone["colour"][..., :3].astype(int)).max(axis=-1) > 40
    shadowed = on_floor & lid_shadow
    assert shadowed.sum() > 30, shadowed.sum()
    difference = np.abs(stacked["colour"][..., :3].astype(int)
                        - alone["colour"][..., :3].astype(int))[shadowed]
    assert difference.max() <= 1, (difference.max(), (difference > 1).sum())
    # without the lid the slabs let light through there: the test can tell the two apart
    assert (unlit[shadowed].max(axis=-1) - alone["colour"][..., :3].astype(int)[shadowed]
            .max(axis=-1)).min() > 20


PLANE_SCENE = """
eyep 0 -8 4  lookp 0 0 0.5  fov 40  screen 120 90
light 1 1 1 point 3 -2 6
surface red ambient 0.1 0.02 0.02 diffuse 0.8 0.2 0.2 specular 0.5 0.5 0.5 specpow 30
surface grey ambient 0.1 0.1 0.1 diffuse 0.7 0.7 0.7 specular 0 0 0
sphere red 1 0 0 1.2
box red 1.6 -0.5 0  2.4 0.3 0.8
{floor}
"""


def test_a_plane_floor_takes_the_shadows_a_finite_floor_takes(renderer):
    """Rayshade's `plane` is a quad 1000 times the scene's reach: rays that started a share of
    the scene's extent off a surface started units off it, and nothing cast a shadow on it.
    Started off by a share of the point's own magnitude, the plane's picture is the finite
    floor's."""
    from wgshade.formats.rayfile import parse_scene

    plane = parse_scene(PLANE_SCENE.format(floor="plane grey 0 0 0  0 0 1"))
    quad = parse_scene(PLANE_SCENE.format(
        floor="poly grey -30 -30 0  30 -30 0  30 30 0  -30 30 0"))
    seen = {}
    for name, scene in (("plane", plane), ("quad", quad)):
        seen[name] = renderer.render(scene, mode="trace", outputs=("colour", "object"))
    on_floor = (seen["plane"]["object"] == 2) & (seen["quad"]["object"] == 2)
    phong = renderer.render(quad, mode="phong")[..., :3].astype(int)
    traced = seen["quad"]["colour"][..., :3].astype(int)
    shadow = on_floor & ((phong - traced).max(axis=-1) > 30)
    assert shadow.sum() > 150, shadow.sum()   # both objects' shadows fall on the floor in view
    difference = np.abs(seen["plane"]["colour"][..., :3].astype(int) - traced)[on_floor]
    assert np.percentile(difference.max(axis=-1), 99) <= 1 and difference.max() <= 3, (
        difference.max(), (difference > 1).sum())


def scaled(scene: Scene, factor: float) -> Scene:
    """The scene `factor` times as large, seen from a camera as much further off."""
    from dataclasses import replace

    objects = [Object(Mesh(obj.mesh.vertices * factor, obj.mesh.faces, obj.mesh.normals),
                      obj.material) for obj in scene.objects]
    lights = [Light.point(tuple(np.multiply(light.position, factor)), light.colour)
              for light in scene.lights]
    camera = replace(scene.camera, eye=tuple(np.multiply(scene.camera.eye, factor)),
                     look=tuple(np.multiply(scene.camera.look, factor)))
    return replace(scene, objects=objects, lights=lights, camera=camera)


def test_shadows_and_mirrors_are_the_same_at_every_scale(renderer):
    """A sphere on a box floor beside a mirror, at 1e-3, 1 and 1e5 times its size: the same
    picture (no acne where the offset is too small, no leak where it is too large)."""
    from wgshade.formats.rayfile import parse_scene

    scene = parse_scene(PLANE_SCENE.format(floor="box grey -6 -6 -0.2  6 6 0")
                        .replace("box red", "box mirror").replace(
                            "surface grey", "surface mirror ambient 0 0 0 diffuse 0.1 0.1 0.1 "
                            "specular 0.9 0.9 0.9 reflect 0.9\nsurface grey"))
    pictures = {factor: renderer.render(scaled(scene, factor), mode="trace",
                                        outputs=("colour", "object"))
                for factor in (1e-3, 1.0, 1e5)}
    same_object = (pictures[1e-3]["object"] == pictures[1.0]["object"]) & (
        pictures[1e5]["object"] == pictures[1.0]["object"])
    assert same_object.mean() > 0.99
    unit = pictures[1.0]["colour"][..., :3].astype(int)
    for factor in (1e-3, 1e5):
        difference = np.abs(pictures[factor]["colour"][..., :3].astype(int) - unit)[same_object]
        assert np.percentile(difference.max(axis=-1), 99.5) <= 1 and difference.max() <= 8, (
            factor, difference.max(), (difference > 1).sum())


def test_a_plane_floor_matches_rayshades_own_picture(renderer):
    """tests/rayshade/plane.png is Rayshade 4.0's picture of plane.ray (ray -S 1 -j): two
    boxes' shadows on an infinite plane, which the trace mode drew without any shadow (968
    pixels more than a level off, p99 121 levels). With the principal point moved a pixel
    (Rayshade samples pixel i at i - 0.5), within a level but at a pixel of an edge."""
    import os
    from dataclasses import replace

    import imageio.v3 as iio

    from wgshade.formats.rayfile import load_scene

    scene = load_scene(os.path.join(RAYSHADE, "plane.ray"), mode="trace")
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    traced = renderer.render(replace(scene, camera=camera), mode="trace")[..., :3].astype(int)
    rayshade = iio.imread(os.path.join(RAYSHADE, "plane.png")).astype(int)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert np.percentile(off, 99.9) <= 1 and (off > 1).sum() <= 5, (off.max(), (off > 1).sum())
    raster = renderer.render(replace(scene, camera=camera), mode="phong")[..., :3].astype(int)
    assert (np.abs(raster - rayshade).max(axis=-1) > 20).sum() > 500   # the shadows


def test_a_small_scenes_plane_floor_covers_the_picture(renderer):
    """A plane was a quad 1000 x max(reach, 1) across: in a scene 1e-4 across, ten million
    times the scene, which the rasteriser drew with holes. Now 1000 times the scene's own
    reach: every pixel below the horizon is the floor, at 1e-4 as at 1."""
    from wgshade.formats.rayfile import parse_scene

    for scale in (1e-4, 1.0):
        def at(*values: float) -> str:
            return " ".join(f"{value * scale:.9g}" for value in values)

        scene = parse_scene(f"""
            eyep {at(0, -9, 5)}  lookp {at(0, 0, 0.6)}  fov 40  screen 240 180
            light 1 1 1 point {at(4, -3, 7)}
            box {at(-2.5, -0.5, 0, -1, 1, 1.2)}
            plane 0 0 0  0 0 1""")
        ids = renderer.render(scene, mode="phong", outputs=("object",))["object"]
        assert np.all(ids[-40:] >= 0), (scale, (ids[-40:] < 0).sum())
