"""The trace mode's hierarchy (wgshade/trace/bvh.py): its leaves placed by the surface area
heuristic, the tree it makes, and the rays walked through it against brute force."""

from __future__ import annotations

import numpy as np
from traced import nearest

from wgshade.geometry.primitives import box, icosphere
from wgshade.scene.camera import Camera
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.trace import bvh


def sphere_on_floor() -> np.ndarray:
    """An icosphere's 5,120 triangles on a floor of 12 large ones: (N, 3, 3)."""
    sphere = icosphere(4, 1.0, (0.0, 0.0, 1.0))
    floor = box(np.array([-6.0, -6.0, -0.2]), np.array([6.0, 6.0, 0.0]))
    return np.concatenate([sphere.vertices[sphere.faces],
                           floor.vertices[floor.faces]]).astype(np.float32)


def half_area(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    size = np.maximum(high - low, 0.0)
    return size[..., 0] * size[..., 1] + size[..., 1] * size[..., 2] + size[..., 2] * size[..., 0]


def tree_cost(triangles: np.ndarray, placed: np.ndarray) -> float:
    """The surface area heuristic's cost of the complete tree over the slots `placed`: each
    inner node's area, and each leaf's times its count, over the root's area."""
    leaves = len(placed) // bvh.LEAF_SIZE
    filled = (placed >= 0).reshape(leaves, bvh.LEAF_SIZE)
    corners = np.where(filled[:, :, None, None],
                       triangles[np.maximum(placed, 0)].reshape(leaves, bvh.LEAF_SIZE, 3, 3),
                       np.nan)
    low = np.nanmin(corners, axis=(1, 2), initial=np.inf)
    high = np.nanmax(corners, axis=(1, 2), initial=-np.inf)
    cost = float((half_area(low, high) * filled.sum(axis=1)).sum())
    while len(low) > 1:
        low, high = np.minimum(low[0::2], low[1::2]), np.maximum(high[0::2], high[1::2])
        cost += float(half_area(low, high).sum())
    return cost / float(half_area(low, high)[0])


def test_every_triangle_has_one_slot_and_each_subtree_no_more_than_its_slots():
    triangles = sphere_on_floor()
    placed = bvh.leaf_placement(triangles)
    assert len(placed) == bvh.LEAF_SIZE * (1 << (-(-len(triangles) // 4) - 1).bit_length())
    assert np.array_equal(np.sort(placed[placed >= 0]), np.arange(len(triangles)))
    # (a leaf's triangles fill its first slots: the shader meets an empty slot as a miss)
    filled = (placed >= 0).reshape(-1, bvh.LEAF_SIZE)
    assert np.all(filled[:, :-1] >= filled[:, 1:])


def test_the_heuristic_halves_the_cost_of_the_morton_order():
    """The leaves the heuristic makes on a tessellated sphere are far tighter than runs of
    the Morton curve; the tree's cost is its measure of the rays' work."""
    triangles = sphere_on_floor()
    placed = bvh.leaf_placement(triangles)
    morton = np.full(len(placed), -1)
    morton[:len(triangles)] = bvh.sorted_order(triangles)
    assert tree_cost(triangles, placed) < 0.7 * tree_cost(triangles, morton)


def test_a_node_split_is_the_cheapest_of_every_position_on_every_axis():
    """Below SAH_CANDIDATES slots every position is weighed: the root's split is the one a
    sweep of every position on each axis finds cheapest, within each side's slots."""
    rng = np.random.default_rng(7)
    centres = rng.uniform(-1.0, 1.0, (13, 3)) * [3.0, 1.0, 0.5]
    triangles = (centres[:, None, :] + rng.normal(0.0, 0.15, (13, 3, 3))).astype(np.float32)
    placed = bvh.leaf_placement(triangles)
    assert len(placed) == 16 and 16 - 1 <= bvh.SAH_CANDIDATES
    low, high = triangles.min(axis=1), triangles.max(axis=1)

    def cost(side: np.ndarray) -> float:
        return float(half_area(low[side].min(axis=0), high[side].max(axis=0)) * len(side))

    best = np.inf
    for axis in range(3):
        order = np.argsort((low + high)[:, axis], kind="stable")
        for count in range(13 - 8, 8 + 1):   # (each side holds at most 8 slots)
            best = min(best, cost(order[:count]) + cost(order[count:]))
    left = placed[:8][placed[:8] >= 0]
    chosen = cost(left) + cost(np.setdiff1d(np.arange(13), left))
    np.testing.assert_allclose(chosen, best, rtol=1e-5)


def test_rays_through_a_soup_of_triangles_meet_the_nearest(renderer):
    """Random triangles of every size and a big floor: the walk finds what testing every
    triangle finds, whatever the tree."""
    rng = np.random.default_rng(3)
    centres = rng.uniform(-2.0, 2.0, (600, 3))
    sizes = rng.choice([0.02, 0.2, 1.0], 600)[:, None, None]
    corners = centres[:, None, :] + sizes * rng.normal(size=(600, 3, 3))
    floor = box(np.array([-5.0, -5.0, -2.5]), np.array([5.0, 5.0, -2.4]))
    vertices = np.concatenate([corners.reshape(-1, 3), floor.vertices])
    faces = np.concatenate([np.arange(1800).reshape(600, 3), floor.faces + 1800])
    soup = Mesh(vertices, faces)
    scene = Scene([Object(soup)], [], Camera(eye=(0, -6, 3), look=(0, 0, 0)))
    origins = rng.uniform(-3.0, 3.0, (2000, 3))
    directions = rng.normal(size=(2000, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    hits = renderer.cast_rays(scene, origins, directions)
    expected, face, _ = nearest(origins, directions, vertices, faces)
    assert np.array_equal(np.isfinite(hits.distance), np.isfinite(expected))
    met = np.isfinite(expected)
    np.testing.assert_allclose(hits.distance[met], expected[met], rtol=1e-4, atol=1e-5)
    assert (hits.face[met] == face[met]).mean() > 0.999
