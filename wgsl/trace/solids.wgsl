//! import bvh, shapes
// The trace mode's rays against the whole scene: the tree over every object outside CSG
// solids, and each solid (Rayshade's union, intersect and difference, csg.c) by intervals
// along the ray. Each of a solid's objects has its own tree; a ray asks each for its next hit,
// and whether a point is inside the solid is a truth table over whether it is inside each
// object (wgshade.scene.Csg.truth_table).
// bvh_trees: the scene's tree outside solids, then each solid's objects' trees: (first node,
// leaf count, first slot, object). csg_solids: (first tree, object count, first table word).
@group({{trace}}) @binding({{trace.trees}}) var<storage, read> bvh_trees: array<vec4u>;
@group({{trace}}) @binding({{trace.solids}}) var<storage, read> csg_solids: array<vec4u>;
@group({{trace}}) @binding({{trace.tables}}) var<storage, read> csg_tables: array<u32>;
// Whether the scene has CSG solids (else the scene's rays see its one tree alone).
override SOLIDS: bool = false;
const MAX_SOLID_OBJECTS: u32 = 16u;
// The most crossings of a solid's objects that one ray follows.
const MAX_CROSSINGS: u32 = 64u;

fn tree_of(index: u32) -> Tree {
    let entry = bvh_trees[index];
    return Tree(entry.x, entry.y, entry.z);
}

// The nearest hit on the ray of anything in the scene.
fn nearest_hit(origin: vec3f, direction: vec3f) -> Hit {
    var best = tree_nearest(tree_of(0u), origin, direction, 0.0, MISSED);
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
    if (tree_occluded(tree_of(0u), origin, direction, reach)) {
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

// The object's next hit on the ray past distance `after` (the same triangle met again from
// the same origin comes to the same distance, so it is not met twice).
fn object_hit(tree: u32, origin: vec3f, direction: vec3f, after: f32) -> Hit {
    return tree_nearest(tree_of(tree), origin, direction, after, MISSED);
}

fn in_solid(table: u32, state: u32) -> bool {
    return ((csg_tables[table + state / 32u] >> (state % 32u)) & 1u) == 1u;
}

// The solid's nearest surface on the ray before `reach`: of its objects' hits in order along
// the ray, the first where the ray goes into or out of the solid. Each object's first hit
// tells whether the ray starts inside it (it leaves it there); each hit after, whether the
// ray is inside it from there on.
fn solid_hit(solid: vec4u, origin: vec3f, direction: vec3f, reach: f32) -> Hit {
    let inverse = slab_inverse(direction);
    let count = min(solid.y, MAX_SOLID_OBJECTS);
    var near = false;
    for (var object = 0u; object < count; object++) {
        near = near || meets_node(tree_of(solid.x + object), 0u, origin, inverse, reach);
    }
    if (!near) {
        return NO_HIT;
    }
    var hits: array<Hit, MAX_SOLID_OBJECTS>;
    var state = 0u;   // bit i: inside the i-th object
    for (var object = 0u; object < count; object++) {
        hits[object] = object_hit(solid.x + object, origin, direction, 0.0);
        if (hits[object].t < MISSED && !enters_object(hits[object], origin, direction)) {
            state |= 1u << object;
        }
    }
    var inside = in_solid(solid.z, state);
    for (var crossing = 0u; crossing < MAX_CROSSINGS; crossing++) {
        var next = 0u;
        for (var object = 1u; object < count; object++) {
            if (hits[object].t < hits[next].t) {
                next = object;
            }
        }
        let hit = hits[next];
        if (hit.t >= reach) {
            break;
        }
        let entering = enters_object(hit, origin, direction);
        let bit = 1u << next;
        state = select(state & ~bit, state | bit, entering);
        if (in_solid(solid.z, state) != inside) {
            // into the solid through the object's outside, or out through its inside (a
            // difference's subtracted object): there its normal points into the solid
            var surface = hit;
            surface.outward = select(-1.0, 1.0, entering != inside);
            return surface;
        }
        hits[next] = object_hit(solid.x + next, origin, direction, hit.t);
    }
    return NO_HIT;
}

// Whether the object is one of a solid's.
fn in_a_solid(object: u32) -> bool {
    for (var tree = 1u; tree < arrayLength(&bvh_trees); tree++) {
        if (bvh_trees[tree].w == object) {
            return true;
        }
    }
    return false;
}
