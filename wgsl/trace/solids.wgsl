//! import bvh, shapes
// The trace mode's rays against the whole scene: the tree over every object outside CSG
// solids, and each solid (Rayshade's union, intersect and difference, csg.c) by its operands'
// hits in order along the ray. Each operand (an object, or a list of them) has its own tree;
// a ray asks each for its next hit and, as Rayshade does, is inside an operand where that
// next hit goes out of it (enters_object). A hit is the solid's surface where the solid holds
// the points on one side of the operand and not those on the other, the other operands as
// they are there: each of the solid's operations counts its operands that hold the point
// (wgshade.trace.scene.solid_program), and a hit asks the operations above its operand.
// bvh_trees: the scene's tree outside solids, then each solid's operands' trees: (first node,
// leaf count, first slot, first object), then each solid's tree over its operands' boxes.
// csg_solids: (first tree, operand count, first word of its tables, operation count).
// csg_tables: a bit for each object, set where it is in a solid; then each solid's box (low,
// high corners), its tree over its operands, its leaves' words and its operations'.
@group({{trace}}) @binding({{trace.trees}}) var<storage, read> bvh_trees: array<vec4u>;
@group({{trace}}) @binding({{trace.solids}}) var<storage, read> csg_solids: array<vec4u>;
@group({{trace}}) @binding({{trace.tables}}) var<storage, read> csg_tables: array<u32>;
// Whether the scene has CSG solids (else the scene's rays see its one tree alone).
override SOLIDS: bool = false;
// The most operations of the scene's solids, and the most of their operands whose next hits a
// ray keeps at once (more wait: solid_hit), each a power of two, as wgshade.trace.scene's
// solid_arrays sizes them: llvmpipe keeps a private array a lane at a time in memory, and
// a frame of small solids took 2.6 times as long with arrays of 64 and 16.
const MAX_SOLID_OPERATIONS: u32 = {{SOLID_OPERATIONS}}u;
const MAX_MET_OPERANDS: u32 = {{MET_OPERANDS}}u;
// The most crossings of a solid's operands that one ray follows.
const MAX_CROSSINGS: u32 = 128u;
const NO_PARENT: u32 = 0xFFFFu;
const HELD: u32 = 0x80000000u;
const EMPTY_SLOT: u32 = 0xFFFFFFFFu;   // (a slot that holds nothing: bvh.EMPTY_SLOT)   // (a met operand's bit: it holds the point)
// Each operation's count of the weights of its operands that hold the point, on the ray
// solid_hit() follows.
var<private> solid_counts: array<u32, MAX_SOLID_OPERATIONS>;

fn tree_of(index: u32) -> Tree {
    let entry = bvh_trees[index];
    return Tree(entry.x, entry.y, entry.z);
}

// The nearest of the unbounded planes outside solids on the ray before `reach`, met one by
// one as Rayshade meets its unbounded objects (their slots come before the first tree's,
// whose first slot is their count).
fn loose_nearest(origin: vec3f, direction: vec3f, reach: f32) -> Hit {
    var best = Hit(reach, 0u, 0.0, 0.0, 1.0);
    for (var slot = 0u; slot < bvh_trees[0].z; slot++) {
        let found = slot_distance(slot, origin, direction, 0.0, best.t);
        if (found.x < best.t) {
            best = Hit(found.x, slot, 0.0, 0.0, 1.0);
        }
    }
    if (best.t >= reach) {
        return NO_HIT;
    }
    return best;
}

// The nearest hit on the ray of anything in the scene.
fn nearest_hit(origin: vec3f, direction: vec3f) -> Hit {
    var best = loose_nearest(origin, direction, MISSED);
    let in_tree = tree_nearest(tree_of(0u), origin, direction, 0.0, best.t);
    if (in_tree.t < best.t) {
        best = in_tree;
    }
    if (SOLIDS) {
        for (var solid = 0u; solid < arrayLength(&csg_solids); solid++) {
            let hit = solid_hit(csg_solids[solid], origin, direction, best.t);
            if (hit.t < best.t) {
                best = hit;
            }
        }
    }
    return best;
}

// Whether anything in the scene lies on the ray before `reach`.
fn occluded(origin: vec3f, direction: vec3f, reach: f32) -> bool {
    if (loose_nearest(origin, direction, reach).t < reach
            || tree_occluded(tree_of(0u), origin, direction, reach)) {
        return true;
    }
    if (SOLIDS) {
        for (var solid = 0u; solid < arrayLength(&csg_solids); solid++) {
            if (solid_hit(csg_solids[solid], origin, direction, reach).t < reach) {
                return true;
            }
        }
    }
    return false;
}

// Whether the ray, at the hit, goes into the object: against an exact shape's normal, or
// against the normal of the triangle's winding, turned out of the object where the first
// corner's w says it points in (Rayshade's PrimEnter asks the surface's own normal, which on
// triangles can face both ways near a silhouette).
fn enters_object(hit: Hit, origin: vec3f, direction: vec3f) -> bool {
    let shape = slot_shape(hit.slot);
    if (shape != NOT_A_SHAPE) {
        return dot(shape_normal(shape, origin + direction * hit.t), direction) < 0.0;
    }
    let a = bvh_triangles[3u * hit.slot];
    let winding = cross(bvh_triangles[3u * hit.slot + 1u].xyz - a.xyz,
                        bvh_triangles[3u * hit.slot + 2u].xyz - a.xyz);
    return a.w * dot(winding, direction) < 0.0;
}

// The operand's next hit on the ray past distance `after` (the same triangle met again from
// the same origin comes to the same distance, so it is not met twice).
fn operand_hit(tree: u32, origin: vec3f, direction: vec3f, after: f32) -> Hit {
    return tree_nearest(tree_of(tree), origin, direction, after, MISSED);
}

// Whether the ray meets the solid's box (at `box` in csg_tables) before `reach`.
fn meets_solid_box(box: u32, origin: vec3f, inverse: vec3f, reach: f32) -> bool {
    let low = bitcast<vec3f>(vec3u(csg_tables[box], csg_tables[box + 1u], csg_tables[box + 2u]));
    let high = bitcast<vec3f>(vec3u(csg_tables[box + 3u], csg_tables[box + 4u],
                                    csg_tables[box + 5u]));
    return box_entry(low, high, origin, inverse, reach) < MISSED;
}

// Whether an operation holds the point at this count (its range: low | high << 16).
fn holds_at(range: u32, count: u32) -> bool {
    return count >= (range & 0xFFFFu) && count <= (range >> 16u);
}

// The counts once the operand of the leaf's word `link` (its operation | its weight << 16)
// comes to hold the point (`held`) or ceases to: up the operations while each changes.
fn recount(operations: u32, leaf_link: u32, held: bool) {
    var link = leaf_link;
    var gained = held;
    loop {
        let operation = link & 0xFFFFu;
        if (operation == NO_PARENT) {
            return;
        }
        let weight = link >> 16u;
        let range = csg_tables[operations + 2u * operation + 1u];
        let before = holds_at(range, solid_counts[operation]);
        solid_counts[operation] = select(solid_counts[operation] - weight,
                                         solid_counts[operation] + weight, gained);
        if (holds_at(range, solid_counts[operation]) == before) {
            return;
        }
        gained = !before;
        link = csg_tables[operations + 2u * operation];
    }
}

// Whether a hit of the leaf's operand (which now holds the point or not: `held`) is the
// solid's surface, the other operands as they are: 1 where the solid is on the operand's
// inside, -1 where it is on its outside (a subtracted operand, whose normal then points into
// the solid), 0 where the solid is on neither side or on both.
fn surface_side(operations: u32, leaf_link: u32, held: bool) -> f32 {
    var link = leaf_link;
    var value = select(0u, 1u, held);
    var side = 1.0;
    loop {
        let operation = link & 0xFFFFu;
        if (operation == NO_PARENT) {
            return side;
        }
        let weight = link >> 16u;
        let range = csg_tables[operations + 2u * operation + 1u];
        let others = solid_counts[operation] - weight * value;
        let with_it = holds_at(range, others + weight);
        if (with_it == holds_at(range, others)) {
            return 0.0;
        }
        side = select(-side, side, with_it);
        value = select(0u, 1u, holds_at(range, solid_counts[operation]));
        link = csg_tables[operations + 2u * operation];
    }
    return 0.0;
}

// The solid's nearest surface on the ray before `reach`: of its operands' hits in order
// along the ray, the first where the solid begins or ends.
fn solid_hit(solid: vec4u, origin: vec3f, direction: vec3f, reach: f32) -> Hit {
    let inverse = slab_inverse(direction);
    if (!meets_solid_box(solid.z, origin, inverse, reach)) {
        return NO_HIT;
    }
    let operands = tree_of(csg_tables[solid.z + 6u]);
    let first_leaf = operands.leaf_count - 1u;
    let leaves = solid.z + 7u;
    let operations = leaves + solid.y;
    // The operands the ray meets past `after` (their boxes, then their trees): each one's
    // next hit, and which operand it is (| HELD where it holds the point, that hit going out
    // of it). Where more are met than the arrays hold, those whose next hits are farthest and
    // that hold no point are left out, and the ray is followed as far as the nearest of
    // those hits; from there it starts again, asking every operand anew.
    var hits: array<Hit, MAX_MET_OPERANDS>;
    var met: array<u32, MAX_MET_OPERANDS>;
    var after = 0.0;
    var crossings = 0u;
    loop {
        for (var operation = 0u; operation < min(solid.w, MAX_SOLID_OPERATIONS); operation++) {
            solid_counts[operation] = 0u;
        }
        var count = 0u;
        var horizon = MISSED;   // the nearest next hit of an operand left out
        // (the operands whose boxes the ray meets: the leaves of the tree over them met in
        // turn, as tree_occluded() walks a tree, to its end)
        var node = 0u;
        var trail = 0u;
        var met_box = meets_node(operands, 0u, origin, inverse, reach);
        loop {
            while (met_box && node < first_leaf) {
                met_box = descend(operands, &node, &trail, origin, inverse, reach);
            }
            for (var k = 0u; met_box && k < LEAF_SIZE; k++) {
                let operand = bvh_slot_faces[operands.first_slot
                                             + (node - first_leaf) * LEAF_SIZE + k].x;
                if (operand == EMPTY_SLOT) {
                    break;   // (a leaf's operands fill its first slots)
                }
                let hit = operand_hit(solid.x + operand, origin, direction, after);
                if (hit.t >= MISSED) {
                    continue;
                }
                let entry = operand | select(HELD, 0u, enters_object(hit, origin, direction));
                if (count == MAX_MET_OPERANDS) {
                    // the farthest next hit of one that holds no point, the new one's too, is
                    // left out (where every one holds a point, the new one is not seen)
                    var out = MAX_MET_OPERANDS;
                    var far = select(hit.t, -1.0, entry >= HELD);
                    for (var j = 0u; j < MAX_MET_OPERANDS; j++) {
                        if (met[j] < HELD && hits[j].t > far) {
                            out = j;
                            far = hits[j].t;
                        }
                    }
                    horizon = select(horizon, min(horizon, far), far >= 0.0);
                    if (out < MAX_MET_OPERANDS) {
                        hits[out] = hit;
                        met[out] = entry;
                    }
                    continue;
                }
                hits[count] = hit;
                met[count] = entry;
                count++;
            }
            if (!next_pending(&node, &trail)) {
                break;
            }
            met_box = true;   // (its box met the ray when its sibling was chosen)
        }
        for (var k = 0u; k < count; k++) {
            if (met[k] >= HELD) {
                recount(operations, csg_tables[leaves + (met[k] & ~HELD)], true);
            }
        }
        let restart = after;
        loop {
            if (count == 0u || crossings == MAX_CROSSINGS) {
                return NO_HIT;
            }
            crossings++;
            var next = 0u;
            for (var k = 1u; k < count; k++) {
                if (hits[k].t < hits[next].t) {
                    next = k;
                }
            }
            let hit = hits[next];
            if (hit.t >= reach) {
                return NO_HIT;
            }
            if (hit.t >= horizon) {
                if (after == restart) {
                    return NO_HIT;   // (no way on: every operand met holds a point)
                }
                break;
            }
            let operand = met[next] & ~HELD;
            let link = csg_tables[leaves + operand];
            let was_held = met[next] >= HELD;
            let side = surface_side(operations, link, was_held);
            if (side != 0.0) {
                var surface = hit;
                surface.outward = side;
                return surface;
            }
            after = hit.t;
            let following = operand_hit(solid.x + operand, origin, direction, hit.t);
            let held = following.t < MISSED && !enters_object(following, origin, direction);
            if (held != was_held) {
                recount(operations, link, held);
            }
            if (following.t < MISSED) {
                hits[next] = following;
                met[next] = operand | select(0u, HELD, held);
            } else {
                count--;
                hits[next] = hits[count];
                met[next] = met[count];
            }
        }
    }
    return NO_HIT;
}

// Whether the object is one of a solid's.
fn in_a_solid(object: u32) -> bool {
    return ((csg_tables[object / 32u] >> (object % 32u)) & 1u) == 1u;
}
