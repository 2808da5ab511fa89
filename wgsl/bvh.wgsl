// Rays through a bounding volume hierarchy over triangles (wgshade/bvh.py), for the trace
// mode and the radiosity solver: a complete binary tree stored breadth first (node i's
// children 2i + 1 and 2i + 2), each node its box's low and high corners, each leaf
// LEAF_SIZE triangle slots in Morton order.
@group(2) @binding(0) var<storage, read> bvh_nodes: array<vec4f>;
@group(2) @binding(1) var<storage, read> bvh_triangles: array<vec4f>;
const MISSED: f32 = 1e30;
const LEAF_SIZE: u32 = {{LEAF_SIZE}}u;

// Whether the ray meets the node's box before `reach` (the slab test).
fn meets_box(node: u32, origin: vec3f, inverse: vec3f, reach: f32) -> bool {
    let t0 = (bvh_nodes[2u * node].xyz - origin) * inverse;
    let t1 = (bvh_nodes[2u * node + 1u].xyz - origin) * inverse;
    let near = max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z));
    let far = min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z));
    return near <= far && far >= 0.0 && near <= reach;
}

// (t, u, v) where the ray meets the slot's triangle, either side, at 0 < t < reach, else
// t = MISSED (Moller-Trumbore).
fn triangle_distance(slot: u32, origin: vec3f, direction: vec3f, reach: f32) -> vec3f {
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
    let hit = abs(det) > 1e-30 && u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < reach;
    return vec3f(select(MISSED, t, hit), u, v);
}

struct Hit {
    t: f32,       // MISSED where nothing is met
    slot: u32,
    u: f32,       // the barycentric weights of the slot's second and third corners
    v: f32,
}

// The nearest triangle on the ray, by the same walk as occluded(), each box pruned by the
// nearest hit so far.
fn nearest_hit(origin: vec3f, direction: vec3f) -> Hit {
    let inverse = 1.0 / direction;
    let first_leaf = arrayLength(&bvh_nodes) / 4u;
    var best = Hit(MISSED, 0u, 0.0, 0.0);
    var node = 0u;
    loop {
        var descend = false;
        if (meets_box(node, origin, inverse, best.t)) {
            if (node >= first_leaf) {
                let first = (node - first_leaf) * LEAF_SIZE;
                for (var k = 0u; k < LEAF_SIZE; k++) {
                    let found = triangle_distance(first + k, origin, direction, best.t);
                    if (found.x < best.t) {
                        best = Hit(found.x, first + k, found.y, found.z);
                    }
                }
            } else {
                descend = true;
            }
        }
        if (descend) {
            node = 2u * node + 1u;
            continue;
        }
        while (node != 0u && (node & 1u) == 0u) {
            node = (node - 1u) / 2u;
        }
        if (node == 0u) {
            break;
        }
        node += 1u;
    }
    return best;
}

// Whether anything lies on the ray before `reach`. The tree is complete and stored breadth
// first, so it is walked without a stack: down to the left child, or past a subtree to the
// next node on its right (up while on a right child, then across to the sibling).
fn occluded(origin: vec3f, direction: vec3f, reach: f32) -> bool {
    let inverse = 1.0 / direction;
    let first_leaf = arrayLength(&bvh_nodes) / 4u;   // 2 (2 L - 1) vec4s: L - 1
    var node = 0u;
    loop {
        var descend = false;
        if (meets_box(node, origin, inverse, reach)) {
            if (node >= first_leaf) {
                let first = (node - first_leaf) * LEAF_SIZE;
                for (var k = 0u; k < LEAF_SIZE; k++) {
                    if (triangle_distance(first + k, origin, direction, reach).x < MISSED) {
                        return true;
                    }
                }
            } else {
                descend = true;
            }
        }
        if (descend) {
            node = 2u * node + 1u;
            continue;
        }
        while (node != 0u && (node & 1u) == 0u) {   // a right child: up
            node = (node - 1u) / 2u;
        }
        if (node == 0u) {
            return false;
        }
        node += 1u;   // the right sibling
    }
    return false;
}
