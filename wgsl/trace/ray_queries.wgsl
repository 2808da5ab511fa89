//! import bvh, solids
// Rays cast on request (Renderer.cast_rays): each ray's nearest hit in the scene, or whether
// anything lies on it before its reach, through the trace mode's hierarchies and CSG solids
// (bvh.wgsl, solids.wgsl), in the device's coordinates.
// Each ray: its origin and reach, its unit direction.
@group({{query}}) @binding({{query.rays}}) var<storage, read> query_rays: array<vec4f>;
// Each ray's answer: (t as bits, face, object, 1) for a hit, (MISSED's bits, 0, 0, 0) for
// none; or, asking only whether anything is in the way, (1 or 0, 0, 0, 0).
@group({{query}}) @binding({{query.answers}}) var<storage, read_write> query_answers: array<vec4u>;

const QUERY_WORKGROUP: u32 = 64u;
// Rays per row of workgroups (a dispatch is at most 65535 workgroups a side).
const QUERY_ROW: u32 = 65535u * QUERY_WORKGROUP;

fn query_index(id: vec3u) -> u32 {
    return id.x + id.y * QUERY_ROW;
}

@compute @workgroup_size(QUERY_WORKGROUP)
fn nearest_hits(@builtin(global_invocation_id) id: vec3u) {
    let ray = query_index(id);
    if (ray >= arrayLength(&query_answers)) {
        return;
    }
    let start = query_rays[2u * ray];
    let hit = nearest_hit(start.xyz, query_rays[2u * ray + 1u].xyz);
    if (hit.t >= min(start.w, MISSED)) {
        query_answers[ray] = vec4u(bitcast<u32>(MISSED), 0u, 0u, 0u);
        return;
    }
    let ids = bvh_slot_faces[hit.slot];
    query_answers[ray] = vec4u(bitcast<u32>(hit.t), ids.x, ids.y, 1u);
}

@compute @workgroup_size(QUERY_WORKGROUP)
fn any_hits(@builtin(global_invocation_id) id: vec3u) {
    let ray = query_index(id);
    if (ray >= arrayLength(&query_answers)) {
        return;
    }
    let start = query_rays[2u * ray];
    let blocked = occluded(start.xyz, query_rays[2u * ray + 1u].xyz, start.w);
    query_answers[ray] = vec4u(select(0u, 1u, blocked), 0u, 0u, 0u);
}
