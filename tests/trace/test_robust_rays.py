"""Rays that the hierarchy's walk used to lose: along a box's plane (an origin on a mesh's edge
or vertex, a direction with zero components), and shadow rays through more transparent
surfaces than a fixed count."""

from __future__ import annotations

import numpy as np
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
    stacked = renderer.render(stack_scene(STACKED, lid=True), mode="trace", outputs=("colour", "object"))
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
