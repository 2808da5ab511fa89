//! import normalise, deferred_lighting
//! provides pixel_runs
// The passes over the covered runs that light nothing, a pixel at a time (pixel_quads.wgsl
// where a tile's rows are whole quads of pixels).

// The pixels first..end (indices into the tile's) painted `value`.
fn paint_pixels(first: u32, end: u32, value: u32) {
    for (var pixel = first; pixel < end; pixel++) {
        pixels[pixel] = value;
    }
}

// The lit colours of the run from `start` encoded, 8 invocations a run: the `lane`th's
// pixels are lane, lane + 8, ...
fn encode_lit_pixels(start: vec2u, lane: u32, divisor: f32) {
    for (var k = 0u; k < WORKGROUP_SIZE / 8u; k++) {
        let pixel = start + vec2u(lane + 8u * k, 0u);
        if (pixel.x < output.width) {
            pixels[pixel.y * output.width + pixel.x] = encode_texel(lit_colour(pixel), divisor);
        }
    }
}
