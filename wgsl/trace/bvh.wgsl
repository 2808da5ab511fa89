//! import slots
// Rays through bounding volume hierarchies over triangles (wgshade/trace/bvh.py), for the trace
// mode and the radiosity solver. Each tree is complete and binary, stored breadth first (node
// i's children 2i + 1 and 2i + 2), each node its box's low and high corners, each leaf
// LEAF_SIZE slots in Morton order, each a triangle or (slots.wgsl) an exact shape; several
// trees may share the buffers.
@group({{trace}}) @binding({{trace.nodes}}) var<storage, read> bvh_nodes: array<vec4f>;
@group({{trace}}) @binding({{trace.triangles}}) var<storage, read> bvh_triangles: array<vec4f>;
// Each slot's face in the scene and its object (bound where a pass asks what a ray met).
@group({{trace}}) @binding({{trace.slot_faces}}) var<storage, read> bvh_slot_faces: array<vec2u>;
const MISSED: f32 = 1e30;
const LEAF_SIZE: u32 = {{LEAF_SIZE}}u;
const EDGE_MARGIN: f32 = 1e-6;

// Where a tree lies in the buffers: its root's node, its count of leaves, its first slot.
struct Tree {
    first_node: u32,
    leaf_count: u32,
    first_slot: u32,
}

// The buffers' one tree, all of them.
fn whole_tree() -> Tree {
    return Tree(0u, arrayLength(&bvh_nodes) / 4u + 1u, 0u);   // 2 (2 L - 1) vec4s
}

// The reciprocal of a ray's direction for the slab test, MISSED where a component is 0 (or
// too small to invert): a ray along a box's plane then meets the box where 0 x inf would give
// NaN, and the ray would miss everything beside it (an origin on a mesh's edge, say).
fn slab_inverse(direction: vec3f) -> vec3f {
    return select(1.0 / direction, vec3f(MISSED), abs(direction) < vec3f(1e-30));
}

// Where the ray enters the node's box (0 from inside it), or MISSED where it does not meet
// it before `reach` (the slab test).
fn box_entry(node: u32, origin: vec3f, inverse: vec3f, reach: f32) -> f32 {
    let t0 = (bvh_nodes[2u * node].xyz - origin) * inverse;
    let t1 = (bvh_nodes[2u * node + 1u].xyz - origin) * inverse;
    let near = max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z));
    let far = min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z));
    return select(MISSED, max(near, 0.0), near <= far && far >= 0.0 && near <= reach);
}

// Whether the ray meets the node's box before `reach`.
fn meets_box(node: u32, origin: vec3f, inverse: vec3f, reach: f32) -> bool {
    return box_entry(node, origin, inverse, reach) < MISSED;
}

// (t, u, v) where the ray meets the slot's triangle, either side, at after < t < reach, else
// t = MISSED (Moller-Trumbore).
fn triangle_distance(slot: u32, origin: vec3f, direction: vec3f, after: f32,
                     reach: f32) -> vec3f {
    let a = bvh_triangles[3u * slot].xyz;
    let edge1 = bvh_triangles[3u * slot + 1u].xyz - a;
    let edge2 = bvh_triangles[3u * slot + 2u].xyz - a;
    let p = cross(direction, edge2);
    let det = dot(p, edge1);
    let inverse = 1.0 / det;
    let s = origin - a;
    let u = dot(p, s) * inverse;
    let q = cross(s, edge1);
    let v = dot(direction, q) * inverse;
    let t = dot(q, edge2) * inverse;
    // (a hair wider than the triangle: no ray slips between two that share an edge)
    let hit = abs(det) > 1e-30 && min(u, v) >= -EDGE_MARGIN && u + v <= 1.0 + EDGE_MARGIN
        && t > after && t < reach;
    return vec3f(select(MISSED, t, hit), u, v);
}

struct Hit {
    t: f32,        // MISSED where nothing is met
    slot: u32,
    u: f32,        // the barycentric weights of the slot's second and third corners
    v: f32,
    outward: f32,  // 1, or -1 where the object's normal points into a CSG solid (difference)
}

const NO_HIT: Hit = Hit(MISSED, 0u, 0.0, 0.0, 1.0);

// From an inner node into the child whose box the ray enters first before `reach`, the
// other left pending where the ray meets it too (a set bit of `trail`); false where the ray
// meets neither.
fn descend(tree: Tree, node: ptr<function, u32>, trail: ptr<function, u32>, origin: vec3f,
           inverse: vec3f, reach: f32) -> bool {
    let left = 2u * *node + 1u;
    let to_left = box_entry(tree.first_node + left, origin, inverse, reach);
    let to_right = box_entry(tree.first_node + left + 1u, origin, inverse, reach);
    if (min(to_left, to_right) >= MISSED) {
        return false;
    }
    *node = select(left + 1u, left, to_left <= to_right);
    *trail = (*trail << 1u) | select(0u, 1u, max(to_left, to_right) < MISSED);
    return true;
}

// From a node whose subtree is done: up to the nearest level with a sibling pending (a set
// bit of `trail`) and across to that sibling, no longer pending; false where nothing is
// pending, and the walk is over.
fn next_pending(node: ptr<function, u32>, trail: ptr<function, u32>) -> bool {
    while (*trail != 0u && (*trail & 1u) == 0u) {
        *trail >>= 1u;
        *node = (*node - 1u) / 2u;
    }
    if (*trail == 0u) {
        return false;
    }
    *trail ^= 1u;
    *node = select(*node + 1u, *node - 1u, (*node & 1u) == 0u);   // (a right child is even)
    return true;
}

// The nearest triangle of the tree on the ray beyond `after` and before `reach`, the tree
// walked front to back: at each inner node into the child the ray enters first, its sibling
// left pending (a bit of `trail` for each level down), and met again, against the nearest
// hit so far, on the way back; with nothing pending the walk is over.
fn tree_nearest(tree: Tree, origin: vec3f, direction: vec3f, after: f32,
                reach: f32) -> Hit {
    let inverse = slab_inverse(direction);
    let first_leaf = tree.leaf_count - 1u;
    var best = Hit(reach, 0u, 0.0, 0.0, 1.0);
    var node = 0u;
    var trail = 0u;
    var met = meets_box(tree.first_node, origin, inverse, reach);
    loop {
        if (met) {
            if (node >= first_leaf) {
                let first = tree.first_slot + (node - first_leaf) * LEAF_SIZE;
                for (var k = 0u; k < LEAF_SIZE; k++) {
                    let found = slot_distance(first + k, origin, direction, after, best.t);
                    if (found.x < best.t) {
                        best = Hit(found.x, first + k, found.y, found.z, 1.0);
                    }
                }
            } else {
                if (descend(tree, &node, &trail, origin, inverse, best.t)) {
                    continue;
                }
            }
        }
        if (!next_pending(&node, &trail)) {
            break;
        }
        met = meets_box(tree.first_node + node, origin, inverse, best.t);
    }
    if (best.t >= reach) {
        return NO_HIT;
    }
    return best;
}

// Whether anything lies on the ray before `reach`: the same walk as tree_nearest(), over at
// the first hit.
fn tree_occluded(tree: Tree, origin: vec3f, direction: vec3f, reach: f32) -> bool {
    let inverse = slab_inverse(direction);
    let first_leaf = tree.leaf_count - 1u;
    var node = 0u;
    var trail = 0u;
    var met = meets_box(tree.first_node, origin, inverse, reach);
    loop {
        if (met) {
            if (node >= first_leaf) {
                let first = tree.first_slot + (node - first_leaf) * LEAF_SIZE;
                for (var k = 0u; k < LEAF_SIZE; k++) {
                    if (slot_distance(first + k, origin, direction, 0.0, reach).x < MISSED) {
                        return true;
                    }
                }
            } else {
                if (descend(tree, &node, &trail, origin, inverse, reach)) {
                    continue;
                }
            }
        }
        if (!next_pending(&node, &trail)) {
            return false;
        }
        met = true;   // (its box met the ray when its sibling was chosen)
    }
    return false;
}
