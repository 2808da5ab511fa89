//! provides pixel_source
// The output pass's source for the modes lit in the render pass: the colour they wrote.
// Read as a storage texture: on lavapipe a little cheaper than a sampled one.
@group({{output}}) @binding({{output.source}}) var linear_colour: texture_storage_2d<rgba16float, read>;

fn linear_pixel(pixel: vec2u) -> vec4f {
    return textureLoad(linear_colour, pixel);
}
