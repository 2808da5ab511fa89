//! import bvh
//! provides slots
// Hierarchies whose slots are all triangles.

fn slot_distance(slot: u32, origin: vec3f, direction: vec3f, after: f32, reach: f32) -> vec3f {
    return triangle_distance(slot, origin, direction, after, reach);
}
