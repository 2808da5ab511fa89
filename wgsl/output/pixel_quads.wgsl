//! import normalise, deferred_lighting
//! provides pixel_runs
// The passes over the covered runs that light nothing, where every row of the tile is whole
// quads of pixels (its width a multiple of 4): they read and write 4 pixels at a time.
// llvmpipe reads and writes storage a lane at a time, so a quad costs it what a pixel does.
// The same buffers as `pixels` and `lit_colours`, seen as quads (2 lit colours a vec4u).
@group({{output}}) @binding({{output.pixels}}) var<storage, read_write> pixel_quads: array<vec4u>;
@group({{output}}) @binding({{output.lit_colours}}) var<storage, read_write> lit_quads: array<vec4u>;

fn paint_pixels(first: u32, end: u32, value: u32) {
    for (var pixel = first; pixel < end; pixel += 4u) {
        pixel_quads[pixel / 4u] = vec4u(value);
    }
}

fn encoded_lit(packed: vec2u, divisor: f32) -> u32 {
    return encode_texel(unpacked_lit(packed), divisor);
}

// 8 invocations a run: the `lane`th's quads are lane, lane + 8.
fn encode_lit_pixels(start: vec2u, lane: u32, divisor: f32) {
    let row = start.y * output.width;
    for (var k = 0u; k < WORKGROUP_SIZE / 32u; k++) {
        let x = start.x + 4u * (lane + 8u * k);
        if (x < output.width) {
            let pair = (row + x) / 2u;
            let lit = array<vec4u, 2>(lit_quads[pair], lit_quads[pair + 1u]);
            pixel_quads[(row + x) / 4u] = vec4u(
                encoded_lit(lit[0].xy, divisor), encoded_lit(lit[0].zw, divisor),
                encoded_lit(lit[1].xy, divisor), encoded_lit(lit[1].zw, divisor));
        }
    }
}
