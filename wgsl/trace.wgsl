// The trace mode's rays, through the scene's bounding volume hierarchy (wgshade/bvh.py): a
// complete binary tree stored breadth first (node i's children 2i + 1 and 2i + 2), each node
// its box's low and high corners, each leaf LEAF_SIZE triangle slots in Morton order.
@group(2) @binding(0) var<storage, read> bvh_nodes: array<vec4f>;
@group(2) @binding(1) var<storage, read> bvh_triangles: array<vec4f>;
// Each slot's face in the scene and its object; the scene's corners and vertex normals.
@group(2) @binding(2) var<storage, read> bvh_slot_faces: array<vec2u>;
@group(2) @binding(3) var<storage, read> trace_normals: array<f32>;
@group(2) @binding(4) var<storage, read> trace_indices: array<u32>;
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

fn vertex_normal(vertex: u32) -> vec3f {
    return vec3f(trace_normals[3u * vertex], trace_normals[3u * vertex + 1u],
                 trace_normals[3u * vertex + 2u]);
}

// Rayshade's mirror (shade.c): the colour seen along the mirrored ray, weighted by the
// surface's reflect x its specular colour, added to the local colour, and so on down the ray
// tree: at most maxdepth reflections, none where the surface's reflectivity is below 1e-5 in
// every channel or the ray's share of the pixel (the product of the reflectivities on its way)
// is not above the cutoff in some channel. A reflected ray that meets nothing sees the
// background. Each hit is lit by the one model, seen along the ray, with its own shadows.
fn reflected(point: vec3f, normal: vec3f, local: vec3f) -> vec3f {
    var colour = local;
    var weight = vec3f(1.0);
    var at = point;
    var facing = normal;
    var direction = select(safe_normalise(point - frame.eye.xyz), -frame.view_direction.xyz,
                           frame.orthographic > 0.0);
    for (var depth = 0u; depth < u32(frame.ray_tree.w); depth++) {
        let reflectivity = material.surface.y * material.specular.rgb;
        weight *= reflectivity;
        if (!any(reflectivity > vec3f(1e-5)) || !any(weight > frame.ray_tree.xyz)) {
            break;
        }
        direction = direction - 2.0 * dot(direction, facing) * facing;
        let start = at + facing * frame.ray_offset;
        let hit = nearest_hit(start, direction);
        if (hit.t >= MISSED) {
            colour += weight * output.background.rgb;
            break;
        }
        let ids = bvh_slot_faces[hit.slot];
        let corners = vec3u(trace_indices[3u * ids.x], trace_indices[3u * ids.x + 1u],
                            trace_indices[3u * ids.x + 2u]);
        let shading = safe_normalise((1.0 - hit.u - hit.v) * vertex_normal(corners.x)
                                    + hit.u * vertex_normal(corners.y)
                                    + hit.v * vertex_normal(corners.z));
        facing = select(shading, -shading, dot(shading, direction) > 0.0);
        at = start + direction * hit.t;
        material = materials[min(ids.y, {{MATERIAL_CAPACITY}}u - 1u)];
        colour += weight * illuminate_from(at, facing, vec3f(1.0), -direction);
    }
    return colour;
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

// Rayshade's shadows: a shadow ray to each light, none for a light with `noshadow` or from
// a surface with `noshadow`. The ray starts frame.ray_offset off the surface, on the light's
// side of it, and stops that far short of a point light.
fn light_visibility(point: vec3f, normal: vec3f, to_light: vec3f, distance: f32,
                    light: Light) -> f32 {
    // (a point turned away from the light gets none of it anyway)
    if (light.cone.z == 0.0 || material.surface.x == 0.0 || dot(normal, to_light) <= 0.0) {
        return 1.0;
    }
    let origin = point + normal * frame.ray_offset;
    return select(1.0, 0.0, occluded(origin, to_light, distance - 2.0 * frame.ray_offset));
}
