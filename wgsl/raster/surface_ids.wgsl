//! interface surface_ids, default surface_objects
// What deferred Phong's surface target carries besides the normal: each pixel's object
// (surface_objects.wgsl), or its face in the scene's numbering with the object and face outputs
// recorded as it is lit (surface_faces.wgsl).
//! fn surface_object(index: u32) -> vec2u
//! fn record_attributes(pixel: vec2u, index: u32, object: vec2u, depth_value: f32)
