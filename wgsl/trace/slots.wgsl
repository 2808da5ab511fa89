//! interface slots, default triangle_slots
// What a hierarchy's leaf slot holds, as bvh.wgsl's walks meet it: a triangle
// (triangle_slots.wgsl, the radiosity solver's), or a triangle or an exact shape
// (shapes.wgsl, the trace mode's and ray queries').
//! fn slot_distance(slot: u32, origin: vec3f, direction: vec3f, after: f32, reach: f32) -> vec3f
