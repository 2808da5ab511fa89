//! interface rays, default untraced
// What the illumination model and deferred lighting ask of the rays cast from a surface point.
// The raster modes cast none (untraced.wgsl: every light is seen, nothing is reflected, each
// pixel sees what the raster pass drew, one pass lights it with every light); the trace
// mode's trace.wgsl casts them through the scene's hierarchies, its lights perhaps in groups.
//! fn light_visibility(point: vec3f, normal: vec3f, to_light: vec3f, distance: f32, light: Light) -> vec3f
//! fn reflected(point: vec3f, normal: vec3f, local: vec3f) -> vec3f
//! fn pixel_colour(point: vec3f, normal: vec3f) -> vec3f
//! struct Seen
//! fn seen_surface(object: u32, point: vec3f, normal: vec3f, covered: bool) -> Seen
//! fn note_loop_limit()
//! fn unlit_share() -> f32
//! fn summed(pixel: vec2u, colour: vec4f) -> vec4f
//! fn summed_in_full() -> bool
