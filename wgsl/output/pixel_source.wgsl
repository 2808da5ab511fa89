//! interface pixel_source
// The output pass's source of each pixel's linear colour: the colour target that the modes lit
// in the render pass wrote (colour_target.wgsl), or deferred Phong's surface lit
// (deferred_lighting.wgsl). Every output pass names its source.
//! fn linear_pixel(pixel: vec2u) -> vec4f
