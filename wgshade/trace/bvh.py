"""A bounding volume hierarchy over a scene's triangles for the trace mode's rays (wgsl/trace/trace.wgsl).

A complete binary tree over leaves of LEAF_SIZE slots (their count a power of two), stored
breadth first: node i's children are 2i + 1 and 2i + 2, so the tree needs no pointers. Which
triangles go down which side is chosen top down by the surface area heuristic (sah_placement),
level by level in vectorised numpy; a subtree holds at most its slots, and the slots a split
leaves over stay empty. Over SAH_LIMIT triangles the build takes the Morton order instead
(sorted_order), to build millions in a second or two. Each node holds its children's boxes
quantised in its own frame (quantised_nodes).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

LEAF_SIZE = 4
# Up to this many triangles the surface area heuristic places them; beyond, the Morton order.
SAH_LIMIT = 1 << 18
# The split positions a node's heuristic weighs on each axis: as many count quantiles of its
# triangles (all positions in nodes that have fewer slots).
SAH_CANDIDATES = 32
# Where an empty leaf's box sits: beyond any ray's reach, so that no ray enters it.
EMPTY_BOX = 3e30


@dataclass
class Hierarchy:
    nodes: np.ndarray       # (2 * node count, 4) uint32: each node's frame and its children's
                            # boxes in it (quantised_nodes)
    triangles: np.ndarray   # (3 * leaf count * LEAF_SIZE, 4) float32: each slot's corners,
                            # the first's w the side its winding's normal points to (1: out);
                            # a shape's slot (w SHAPE_SLOT) holds its index in x, the rest 0
    leaf_count: int
    slot_faces: np.ndarray  # (leaf count * LEAF_SIZE, 2) uint32: each slot's face in the
                            # scene and its object (EMPTY_SLOT where none)


EMPTY_SLOT = 0xFFFFFFFF
# The first corner's w of a slot that holds an exact shape (wgsl/trace/shapes.wgsl).
SHAPE_SLOT = 2.0


def shape_stand_ins(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """(N, 3, 3) triangles whose boxes and centres are those of the boxes low..high (N, 3):
    a shape's place in the hierarchy."""
    return np.stack([low, high, (low + high) / 2.0], axis=1)


def _spread_bits(values: np.ndarray) -> np.ndarray:
    """10-bit integers with two zero bits between each of their bits (for Morton codes)."""
    v = values.astype(np.uint32) & np.uint32(0x3FF)
    v = (v | (v << np.uint32(16))) & np.uint32(0x030000FF)
    v = (v | (v << np.uint32(8))) & np.uint32(0x0300F00F)
    v = (v | (v << np.uint32(4))) & np.uint32(0x030C30C3)
    return (v | (v << np.uint32(2))) & np.uint32(0x09249249)


def morton_codes(points: np.ndarray) -> np.ndarray:
    """30-bit Morton codes of points (N, 3) within their own bounds."""
    low, high = points.min(axis=0), points.max(axis=0)
    scaled = (points - low) / np.maximum(high - low, 1e-30)
    cells = np.clip(scaled * 1024.0, 0, 1023).astype(np.uint32)
    return (_spread_bits(cells[:, 0]) << np.uint32(2)) | (_spread_bits(cells[:, 1])
                                                          << np.uint32(1)) | _spread_bits(
        cells[:, 2])


def _decoded(low: np.ndarray, steps: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """low + steps x scale in float32, as bvh.wgsl decodes a plane (scale a power of two, so
    the product is exact and only the sum rounds)."""
    return (low.astype(np.float32) + steps.astype(np.float32) * scale).astype(np.float32)


def quantised_nodes(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The nodes (N, 3 low and high corners, breadth first; inf to -inf where empty) as bvh.wgsl
    reads them, two vec4u a node: its frame (its low corner as float32 bits, and in w the
    biased exponent of each axis's step, a power of two at least 1/255 of its extent), then
    its two children's boxes in steps of the frame, a byte a plane (the left child's low x,
    y, z, high x, y, z, then the right's; 255 to 0 on x where a child is empty). Each plane is
    rounded outward, checked in float32 as the shader decodes it: a child's box holds all it
    did, and a node is read in one load where its two children's boxes took four."""
    low = np.asarray(low, np.float32)
    high = np.asarray(high, np.float32)
    count = len(low)
    empty = ~np.all(low <= high, axis=1)
    frame_low = np.where(empty[:, None], np.float32(EMPTY_BOX), low).astype(np.float32)
    extent = np.where(empty[:, None], 0.0, high.astype(np.float64) - low)
    with np.errstate(divide="ignore"):
        exponent = np.ceil(np.log2(np.maximum(extent / 255.0, 2.0 ** -126)))
    exponent = np.clip(exponent, -126, 127)
    for _ in range(2):   # (where the float32 sum rounds the top step under the corner)
        short = ~empty[:, None] & (_decoded(frame_low, np.full_like(low, 255.0),
                                            np.exp2(exponent).astype(np.float32)) < high)
        exponent = np.minimum(exponent + short, 127)
    scale = np.exp2(exponent).astype(np.float32)
    biased = (exponent + 127).astype(np.uint32)
    nodes = np.zeros((count, 2, 4), np.uint32)
    nodes[:, 0, :3] = frame_low.view(np.uint32)
    nodes[:, 0, 3] = biased[:, 0] | (biased[:, 1] << 8) | (biased[:, 2] << 16)
    inner = np.arange(count) < count // 2   # (a complete tree's: nodes with children)
    planes = np.zeros((count, 12), np.uint32)
    for side in (0, 1):
        child = np.minimum(2 * np.arange(count) + 1 + side, count - 1)
        child_low, child_high = low[child], high[child]
        with np.errstate(invalid="ignore", over="ignore"):
            steps_low = np.clip(np.floor((child_low.astype(np.float64) - frame_low) / scale),
                                0, 255)
            steps_high = np.clip(np.ceil((child_high.astype(np.float64) - frame_low) / scale),
                                 0, 255)
            for _ in range(2):
                steps_low -= (steps_low > 0) & (_decoded(frame_low, steps_low, scale)
                                                > child_low)
                steps_high += (steps_high < 255) & (_decoded(frame_low, steps_high, scale)
                                                    < child_high)
        vacant = empty[child] | ~inner
        steps_low[vacant], steps_high[vacant] = 255, 0
        planes[:, 6 * side:6 * side + 3] = steps_low
        planes[:, 6 * side + 3:6 * side + 6] = steps_high
    packed = planes.reshape(count, 3, 4)
    nodes[:, 1, :3] = (packed[..., 0] | (packed[..., 1] << 8) | (packed[..., 2] << 16)
                       | (packed[..., 3] << 24))
    return nodes.reshape(2 * count, 4)


def sorted_order(triangles: np.ndarray) -> np.ndarray:
    """The triangles' order in the leaves: by size class (powers of two of their boxes'
    diagonals, the largest first), then along the Morton curve. A few large triangles (a
    floor) among many small ones would otherwise swell the boxes of every subtree they fall
    in; grouped, they swell only one."""
    if not len(triangles):
        return np.zeros(0, np.int64)
    extent = np.linalg.norm((triangles.max(axis=1) - triangles.min(axis=1)).astype(np.float64),
                            axis=1)
    size_class = np.floor(np.log2(np.maximum(extent, 1e-30)))
    return np.lexsort((morton_codes(triangles.mean(axis=1)), -size_class))


def leaf_placement(triangles: np.ndarray) -> np.ndarray:
    """Each slot's triangle (-1 for none) for triangles (N, 3, 3): the leaves' slots, leaf
    after leaf, their count the smallest power of two that holds them all."""
    count = len(triangles)
    leaf_count = 1 << (max(1, -(-count // LEAF_SIZE)) - 1).bit_length()
    if count <= SAH_LIMIT:
        return sah_placement(triangles, leaf_count)
    placed = np.full(leaf_count * LEAF_SIZE, -1, np.int64)
    placed[:count] = sorted_order(triangles)
    return placed


def half_area(low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Half the surface area of boxes low..high (3, ...), 0 for an empty one."""
    size = np.maximum(high - low, np.float32(0.0))
    return size[0] * (size[1] + size[2]) + size[1] * size[2]


def running(ufunc: np.ufunc, values: np.ndarray, reverse: bool = False) -> np.ndarray:
    """ufunc (minimum or maximum) of values along their last axis up to each position (from
    the end where `reverse`), in log2 of its length vectorised passes (ufunc.accumulate goes
    an element at a time)."""
    done = values[..., ::-1] if reverse else values
    step = 1
    while step < done.shape[-1]:
        next_done = done.copy()
        ufunc(done[..., step:], done[..., :-step], out=next_done[..., step:])
        done, step = next_done, 2 * step
    return done[..., ::-1] if reverse else done


def sah_split(items: np.ndarray, counts: np.ndarray, low: np.ndarray, high: np.ndarray,
              centres: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For nodes each holding counts[r] triangles in the row items[r] (R, W slots; -1 for
    none, last), and each child W / 2 slots: each row ordered along the axis chosen and how
    many of its first go left, the split the surface area heuristic finds cheapest (children's
    areas times their counts) among SAH_CANDIDATES positions on each axis. low, high and
    centres (3, N + 1) are the triangles' boxes and centres, the last an empty one's."""
    rows, width = items.shape
    half = width // 2
    least, most = np.maximum(1, counts - half), np.minimum(counts - 1, half)
    if width - 1 <= SAH_CANDIDATES:
        positions = np.broadcast_to(np.arange(1, width), (rows, width - 1))
    else:
        steps = np.arange(SAH_CANDIDATES) / (SAH_CANDIDATES - 1)
        positions = np.rint(least[:, None] + (most - least)[:, None] * steps).astype(np.int64)
    usable = (positions >= least[:, None]) & (positions <= most[:, None])
    # (bin k runs from position k - 1 to position k; the first from 0, the last to the end)
    starts = np.concatenate([np.zeros((rows, 1), np.int64), positions], axis=1)
    empty_bin = np.diff(starts, axis=1, append=width) == 0
    flat_starts = (starts + width * np.arange(rows)[:, None]).reshape(-1)
    best_cost = np.full(rows, np.inf, np.float32)
    best_split = counts.copy()
    best_items = items
    for axis in range(3):
        ordered = np.take_along_axis(items, np.argsort(centres[axis][items], axis=1), axis=1)
        bins_low = np.minimum.reduceat(low[:, ordered].reshape(3, -1), flat_starts, axis=1)
        bins_high = np.maximum.reduceat(high[:, ordered].reshape(3, -1), flat_starts, axis=1)
        bins_low = np.where(empty_bin.reshape(-1), np.inf, bins_low).reshape(3, rows, -1)
        bins_high = np.where(empty_bin.reshape(-1), -np.inf, bins_high).reshape(3, rows, -1)
        left = half_area(running(np.minimum, bins_low), running(np.maximum, bins_high))
        right = half_area(running(np.minimum, bins_low, reverse=True),
                          running(np.maximum, bins_high, reverse=True))
        cost = np.where(usable, left[:, :-1] * positions
                        + right[:, 1:] * (counts[:, None] - positions), np.inf)
        chosen = cost.argmin(axis=1)
        lowest = cost[np.arange(rows), chosen]
        better = lowest < best_cost
        best_cost = np.where(better, lowest, best_cost)
        best_split = np.where(better, positions[np.arange(rows), chosen], best_split)
        best_items = np.where(better[:, None], ordered, best_items)
    return best_items, best_split


def sah_placement(triangles: np.ndarray, leaf_count: int) -> np.ndarray:
    """leaf_placement's slots by the surface area heuristic: from the root down, each node's
    triangles split between its children as sah_split finds cheapest, each child's at the
    start of its slots; a node of at most LEAF_SIZE keeps them all on its left."""
    count = len(triangles)
    items = np.full((1, leaf_count * LEAF_SIZE), -1, np.int64)
    items[0, :count] = np.arange(count)
    low = np.full((3, count + 1), np.inf, np.float32)
    high = np.full((3, count + 1), -np.inf, np.float32)
    low[:, :count] = triangles.min(axis=1).T
    high[:, :count] = triangles.max(axis=1).T
    centres = np.full((3, count + 1), np.inf, np.float32)
    centres[:, :count] = low[:, :count] + high[:, :count]
    while items.shape[1] > LEAF_SIZE:
        rows, width = items.shape
        counts = (items >= 0).sum(axis=1)
        splitting = np.flatnonzero(counts > LEAF_SIZE)
        if not len(splitting):
            break
        ordered, split = items.copy(), counts.copy()
        ordered[splitting], split[splitting] = sah_split(items[splitting], counts[splitting],
                                                         low, high, centres)
        place = np.arange(width // 2)
        left = np.where(place < split[:, None], ordered[:, :width // 2], -1)
        beyond = split[:, None] + place
        right = np.where(beyond < counts[:, None],
                         np.take_along_axis(ordered, np.minimum(beyond, width - 1), axis=1), -1)
        items = np.stack([left, right], axis=1).reshape(2 * rows, width // 2)
    return items.reshape(-1)


def build(triangles: np.ndarray, objects: np.ndarray | None = None,
          faces: np.ndarray | None = None, sides: np.ndarray | None = None,
          shapes: np.ndarray | None = None) -> Hierarchy:
    """The hierarchy over triangles (N, 3 corners, 3) in the device's coordinates, the n-th
    the scene's face `faces[n]` (n where not given), of object `objects[n]` (0 where not
    given), the normal of its winding pointing out of its object where `sides[n]` is 1, in
    where it is -1 (1 where not given). Where `shapes[n]` is not -1 the n-th is that exact
    shape's stand-in (shape_stand_ins), its slot the shape's."""
    triangles = np.asarray(triangles, np.float32).reshape(-1, 3, 3)
    count = len(triangles)
    placed = leaf_placement(triangles)
    leaf_count = len(placed) // LEAF_SIZE
    filled = placed >= 0
    order = placed[filled]
    at = np.flatnonzero(filled)
    slots = np.zeros((len(placed), 3, 3), np.float32)
    slots[at] = triangles[order]
    # Each leaf's box over its filled slots; an empty leaf's far out of every ray's way.
    corners = slots.reshape(leaf_count, LEAF_SIZE, 3, 3)
    mask = filled.reshape(leaf_count, LEAF_SIZE)[:, :, None, None]
    low = np.where(mask, corners, np.inf).min(axis=(1, 2))
    high = np.where(mask, corners, -np.inf).max(axis=(1, 2))
    levels = [(low, high)]   # (an empty leaf's box: inf to -inf, taken by no union)
    while len(levels[-1][0]) > 1:
        below_low, below_high = levels[-1]
        levels.append((np.minimum(below_low[0::2], below_low[1::2]),
                       np.maximum(below_high[0::2], below_high[1::2])))
    nodes = quantised_nodes(np.concatenate([level[0] for level in reversed(levels)]),
                            np.concatenate([level[1] for level in reversed(levels)]))
    corners_out = np.zeros((len(slots) * 3, 4), np.float32)
    corners_out[:, :3] = slots.reshape(-1, 3)
    corners_out[3 * at, 3] = 1.0 if sides is None else np.asarray(sides)[order]
    if shapes is not None:
        shape_of = np.asarray(shapes)[order]
        shape_slots = at[shape_of >= 0]
        corners_out[3 * shape_slots[:, None] + np.arange(3)] = 0.0
        corners_out[3 * shape_slots, 0] = shape_of[shape_of >= 0]
        corners_out[3 * shape_slots, 3] = SHAPE_SLOT
    slot_faces = np.full((len(slots), 2), EMPTY_SLOT, np.uint32)
    slot_faces[at, 0] = order if faces is None else np.asarray(faces, np.uint32)[order]
    slot_faces[at, 1] = (np.zeros(count, np.uint32) if objects is None
                         else np.asarray(objects, np.uint32)[order])
    return Hierarchy(nodes, corners_out, leaf_count, slot_faces)


@dataclass
class Forest:
    """Several hierarchies in one set of buffers: the scene's outside CSG solids first, then
    one for each operand of a solid, over its objects (a solid's ray asks each of its
    operands for its next hit), then one for each solid over its operands' boxes, each slot's
    face its operand's place in the solid (a solid's ray asks only the operands whose boxes
    it meets)."""

    hierarchy: Hierarchy    # the trees' nodes, slots and slot faces, one after another
    trees: np.ndarray       # (tree count, 4) uint32: first node, leaf count, first slot, and
                            # the first of its objects (0 for the first tree)


def build_forest(triangles: np.ndarray, objects: np.ndarray, apart: list[tuple[int, ...]],
                 sides: np.ndarray | None = None, faces: np.ndarray | None = None,
                 shapes: np.ndarray | None = None, loose: np.ndarray | None = None,
                 solid_operands: tuple[int, ...] = ()) -> Forest:
    """The scene's triangles (N, 3, 3), the n-th of object objects[n] (its winding's normal
    pointing out where sides[n] is 1), the scene's face faces[n] (n where not given), the
    stand-in of exact shape shapes[n] where that is not -1: one tree over those of objects
    in no group of `apart`, then a tree for each group of objects in `apart`, in that
    order; then, for each solid of `solid_operands[s]` of those groups in turn, a tree over
    their boxes. The shapes where loose[n] (unbounded planes outside the groups) are in no
    tree: their slots come first, and the first tree's first slot is their count (solids.wgsl
    meets them before the tree)."""
    triangles = np.asarray(triangles, np.float32).reshape(-1, 3, 3)
    objects = np.asarray(objects, np.int64)
    entries = np.arange(len(triangles))
    grouped = [index for group in apart for index in group]
    sides = np.ones(len(triangles), np.float32) if sides is None else np.asarray(sides)
    faces = entries if faces is None else np.asarray(faces)
    shapes = np.full(len(triangles), -1) if shapes is None else np.asarray(shapes)
    loose = np.zeros(len(triangles), bool) if loose is None else np.asarray(loose, bool)
    outside = ~np.isin(objects, grouped)
    chosen = [entries[outside & ~loose]] + [entries[np.isin(objects, group)]
                                            for group in apart]
    trees = [build(triangles[picked], objects[picked], faces[picked], sides[picked],
                   shapes[picked]) for picked in chosen]
    boxes = [(triangles[picked].reshape(-1, 3).min(axis=0), triangles[picked].reshape(-1, 3)
              .max(axis=0)) if len(picked) else (np.zeros(3), np.zeros(3))
             for picked in chosen[1:]]
    first = 0
    for count in solid_operands:
        low, high = (np.array(corner) for corner in zip(*boxes[first:first + count]))
        trees.append(build(shape_stand_ins(low, high), faces=np.arange(count)))
        first += count
    apart_slots = entries[outside & loose]
    loose_slots = np.zeros((3 * len(apart_slots), 4), np.float32)
    loose_slots[0::3, 0] = shapes[apart_slots]
    loose_slots[0::3, 3] = SHAPE_SLOT
    loose_faces = np.stack([faces[apart_slots], objects[apart_slots]], axis=1).astype(np.uint32)
    first_nodes = np.cumsum([0] + [len(tree.nodes) // 2 for tree in trees[:-1]])
    first_slots = np.cumsum([len(apart_slots)] + [len(tree.slot_faces) for tree in trees[:-1]])
    owners = [0] + [group[0] for group in apart] + [0] * len(solid_operands)
    table = np.array([[node, tree.leaf_count, slot, owner] for node, slot, tree, owner in
                      zip(first_nodes, first_slots, trees, owners)], np.uint32)
    return Forest(Hierarchy(np.concatenate([tree.nodes for tree in trees]),
                            np.concatenate([loose_slots] + [tree.triangles for tree in trees]),
                            sum(tree.leaf_count for tree in trees),
                            np.concatenate([loose_faces] + [tree.slot_faces for tree in trees])),
                  table)
