//! import slots
// Rays through bounding volume hierarchies over triangles (wgshade/trace/bvh.py), for the trace
// mode and the radiosity solver. Each tree is complete and binary, stored breadth first (node
// i's children 2i + 1 and 2i + 2), each leaf LEAF_SIZE slots in Morton order, each a triangle or
// (slots.wgsl) an exact shape; several trees may share the buffers. Each node is two vec4u
// (wgshade/trace/bvh.py, quantised_nodes): its frame, its low corner's float bits and each
// axis's step (a power of two, its biased exponent a byte of w), then its two children's boxes
// in whole steps of it, a byte a plane, rounded outward. llvmpipe reads storage a lane at a
// time, a load for each word: a node's children cost 7 words, where their boxes took 16.
@group({{trace}}) @binding({{trace.nodes}}) var<storage, read> bvh_nodes: array<vec4u>;
@group({{trace}}) @binding({{trace.triangles}}) var<storage, read> bvh_triangles: array<vec4f>;
// Each slot's face in the scene and its object (bound where a pass asks what a ray met).
@group({{trace}}) @binding({{trace.slot_faces}}) var<storage, read> bvh_slot_faces: array<vec2u>;
const MISSED: f32 = 1e30;
const LEAF_SIZE: u32 = {{LEAF_SIZE}}u;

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

// Where the ray enters the box low..high (0 from inside it), or MISSED where it does not meet
// it before `reach` (the slab test). The far distance is widened by its rounding (Pharr,
// Jakob and Humphreys' 1 + 2 gamma(3)): a ray that grazes the box, through a triangle's edge
// or corner on its face, is not lost to a distance rounded short.
const SLAB_ROUNDING: f32 = 1.0 + 2.0 * 3.0 * 5.96e-8 / (1.0 - 3.0 * 5.96e-8);
fn box_entry(low: vec3f, high: vec3f, origin: vec3f, inverse: vec3f, reach: f32) -> f32 {
    let t0 = (low - origin) * inverse;
    let t1 = (high - origin) * inverse;
    let near = max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z));
    let far = min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z)) * SLAB_ROUNDING;
    return select(MISSED, max(near, 0.0), near <= far && far >= 0.0 && near <= reach);
}

// A node's frame: its low corner and each axis's step.
struct NodeFrame {
    low: vec3f,
    step: vec3f,
}

fn node_frame(node: u32) -> NodeFrame {
    let head = bvh_nodes[2u * node];
    let biased = vec3u(head.w & 255u, (head.w >> 8u) & 255u, (head.w >> 16u) & 255u);
    return NodeFrame(bitcast<vec3f>(head.xyz), bitcast<vec3f>(biased << vec3u(23u)));
}

// The byte `index` (0 to 11) of a node's children's planes.
fn plane_step(planes: vec3u, index: u32) -> f32 {
    return f32((planes[index / 4u] >> (8u * (index % 4u))) & 255u);
}

// Where the ray enters the box of the node's child on `side` (0 left, 1 right), decoded from
// the node's frame and planes, or MISSED (an empty child: its low x step above its high).
fn child_entry(frame: NodeFrame, planes: vec3u, side: u32, origin: vec3f, inverse: vec3f,
               reach: f32) -> f32 {
    let first = 6u * side;
    let low_steps = vec3f(plane_step(planes, first), plane_step(planes, first + 1u),
                          plane_step(planes, first + 2u));
    let high_steps = vec3f(plane_step(planes, first + 3u), plane_step(planes, first + 4u),
                           plane_step(planes, first + 5u));
    let entry = box_entry(frame.low + low_steps * frame.step, frame.low + high_steps * frame.step,
                          origin, inverse, reach);
    return select(entry, MISSED, low_steps.x > high_steps.x);
}

// Where the ray enters the box of the tree's node (0 from inside it), or MISSED: the root's is
// its frame, another's is decoded from its parent.
fn node_entry(tree: Tree, node: u32, origin: vec3f, inverse: vec3f, reach: f32) -> f32 {
    if (node == 0u) {
        let frame = node_frame(tree.first_node);
        return box_entry(frame.low, frame.low + 255.0 * frame.step, origin, inverse, reach);
    }
    let parent = tree.first_node + (node - 1u) / 2u;
    return child_entry(node_frame(parent), bvh_nodes[2u * parent + 1u].xyz, (node - 1u) & 1u,
                       origin, inverse, reach);
}

// Whether the ray meets the box of the tree's node before `reach`.
fn meets_node(tree: Tree, node: u32, origin: vec3f, inverse: vec3f, reach: f32) -> bool {
    return node_entry(tree, node, origin, inverse, reach) < MISSED;
}

// (t, u, v) where the ray meets the slot's triangle, either side, at after < t < reach, else
// t = MISSED: Woop, Benthin and Wald's watertight test (JCGT 2013). The corners, relative to
// the origin, are sheared so that the ray runs down the z axis; the edge functions at the
// origin then depend only on the edge's two corners, computed alike for both triangles that
// share it, so a ray through an edge meets exactly one of them: never neither, and where the
// edge passes exactly through the origin, the one a fixed direction (+x, then +y) leads into.
fn triangle_distance(slot: u32, origin: vec3f, direction: vec3f, after: f32,
                     reach: f32) -> vec3f {
    return triangle_crossing(bvh_triangles[3u * slot].xyz, bvh_triangles[3u * slot + 1u].xyz,
                             bvh_triangles[3u * slot + 2u].xyz, origin, direction, after, reach);
}

// (t, u, v) where the ray meets the triangle of corners a, b and c, as triangle_distance.
fn triangle_crossing(corner_a: vec3f, corner_b: vec3f, corner_c: vec3f, origin: vec3f,
                     direction: vec3f, after: f32, reach: f32) -> vec3f {
    let size = abs(direction);
    let kz = select(select(2u, 1u, size.y > size.z), 0u, size.x > size.y && size.x > size.z);
    let kx = select(kz + 1u, 0u, kz == 2u);
    let ky = select(kx + 1u, 0u, kx == 2u);
    let shear = vec3f(direction[kx], direction[ky], 1.0) / direction[kz];
    let a = sheared(corner_a - origin, kx, ky, kz, shear);
    let b = sheared(corner_b - origin, kx, ky, kz, shear);
    let c = sheared(corner_c - origin, kx, ky, kz, shear);
    // (the edge functions opposite a, b and c: twice the signed areas the origin makes)
    let edges = vec3f(c.x * b.y - c.y * b.x, a.x * c.y - a.y * c.x, b.x * a.y - b.y * a.x);
    let det = edges.x + edges.y + edges.z;
    let side = sign(det);
    let rise = vec3f(c.y - b.y, a.y - c.y, b.y - a.y) * side;
    let run = vec3f(b.x - c.x, c.x - a.x, a.x - b.x) * side;
    let on_edge_inside = select(run > vec3f(0.0), rise > vec3f(0.0), rise != vec3f(0.0));
    let inside = all((edges * side > vec3f(0.0)) | ((edges == vec3f(0.0)) & on_edge_inside));
    let t = dot(edges, vec3f(a.z, b.z, c.z)) / det;
    let hit = det != 0.0 && inside && t > after && t < reach;
    return vec3f(select(MISSED, t, hit), edges.y / det, edges.z / det);
}

// A corner relative to the ray's origin in the ray's sheared frame: x and y across the ray,
// z its distance along it.
fn sheared(p: vec3f, kx: u32, ky: u32, kz: u32, shear: vec3f) -> vec3f {
    return vec3f(p[kx] - shear.x * p[kz], p[ky] - shear.y * p[kz], shear.z * p[kz]);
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
    let frame = node_frame(tree.first_node + *node);
    let planes = bvh_nodes[2u * (tree.first_node + *node) + 1u].xyz;
    let to_left = child_entry(frame, planes, 0u, origin, inverse, reach);
    let to_right = child_entry(frame, planes, 1u, origin, inverse, reach);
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
// hit so far, on the way back; with nothing pending the walk is over. Rays of a SIMD vector
// walk together: each goes down to its next leaf (those there first wait), then all test
// their leaves at once, so that the leaf's tests run once a leaf and not at every step down
// (llvmpipe runs a branch for all lanes where any takes it).
fn tree_nearest(tree: Tree, origin: vec3f, direction: vec3f, after: f32,
                reach: f32) -> Hit {
    let inverse = slab_inverse(direction);
    let first_leaf = tree.leaf_count - 1u;
    var best = Hit(reach, 0u, 0.0, 0.0, 1.0);
    var node = 0u;
    var trail = 0u;
    var met = meets_node(tree, 0u, origin, inverse, reach);
    loop {
        while (met && node < first_leaf) {
            met = descend(tree, &node, &trail, origin, inverse, best.t);
        }
        if (met) {
            let first = tree.first_slot + (node - first_leaf) * LEAF_SIZE;
            for (var k = 0u; k < LEAF_SIZE; k++) {
                let found = slot_distance(first + k, origin, direction, after, best.t);
                if (found.x < best.t) {
                    best = Hit(found.x, first + k, found.y, found.z, 1.0);
                }
            }
        }
        if (!next_pending(&node, &trail)) {
            break;
        }
        met = meets_node(tree, node, origin, inverse, best.t);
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
    var met = meets_node(tree, 0u, origin, inverse, reach);
    loop {
        while (met && node < first_leaf) {
            met = descend(tree, &node, &trail, origin, inverse, reach);
        }
        if (met) {
            let first = tree.first_slot + (node - first_leaf) * LEAF_SIZE;
            for (var k = 0u; k < LEAF_SIZE; k++) {
                if (slot_distance(first + k, origin, direction, 0.0, reach).x < MISSED) {
                    return true;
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
