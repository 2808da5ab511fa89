//! import pixel_source
// The output pass: linear colour to rgba8 pixels in a buffer that is mapped for readback.
// The colour comes from linear_pixel(), which colour_target.wgsl or deferred_lighting.wgsl
// provides; alpha 0 marks background, which is painted with the background colour and takes
// no part in normalisation.
// linear_pixel() is called in uniform control flow, out-of-range pixels reading the row's
// last one: inside a branch llvmpipe loads uniforms lane by lane, and lighting reads many.
{{STRUCTS}}

@group({{output}}) @binding({{output.output}}) var<uniform> output: Output;
@group({{output}}) @binding({{output.pixels}}) var<storage, read_write> pixels: array<u32>;
// The largest channel value seen (as the bits of a non-negative f32, which order like u32),
// over one image (`frame`) or over every frame of an animation (`sequence`).
@group({{output}}) @binding({{output.peak}}) var<storage, read_write> peak: atomic<u32>;

// Pipeline constants, so that each variant compiles to straight code.
override NORMALISE_MODE: u32 = 0u;  // one of these (wgshade/gpu/layout.py's NORMALISE_MODES):
{{NORMALISE_MODES}}
override APPLY_GAMMA: bool = false;
override WORKGROUP_SIZE: u32 = 64u;  // OUTPUT_WORKGROUP_SIZE in wgshade/gpu/pipelines.py
// The pixels of a row that each invocation handles, per entry point and source
// (OUTPUT_PIXELS_PER_INVOCATION in wgshade/gpu/pipelines.py).
override PIXELS_PER_INVOCATION: u32 = 8u;

fn largest_channel(colour: vec3f) -> f32 {
    return max(colour.r, max(colour.g, colour.b));
}

// Linear colour brought into range before encoding (which saturates what is left over).
fn normalised(colour: vec3f, divisor: f32) -> vec3f {
    if (NORMALISE_MODE == NORMALISE_MAX) {
        return colour / max(largest_channel(colour), 1.0);
    }
    if (NORMALISE_MODE == NORMALISE_FRAME || NORMALISE_MODE == NORMALISE_SEQUENCE) {
        return colour / divisor;
    }
    return colour;
}

fn encode(colour: vec3f) -> u32 {
    var value = saturate(colour);
    if (APPLY_GAMMA) {
        value = pow(value, vec3f(output.inverse_gamma));
    }
    return pack4x8unorm(vec4f(value, 1.0));
}

// What frame and sequence normalisation divide by; 1 for the others.
fn peak_divisor() -> f32 {
    if (NORMALISE_MODE == NORMALISE_FRAME || NORMALISE_MODE == NORMALISE_SEQUENCE) {
        // An all-black picture has peak 0: any positive divisor leaves it black.
        return max(bitcast<f32>(atomicLoad(&peak)), 1e-30);
    }
    return 1.0;
}

// A linear colour's (alpha 0: background) part in the peak: its largest channel, 0 for
// background.
fn peak_share(texel: vec4f) -> f32 {
    return select(0.0, largest_channel(texel.rgb), texel.a != 0.0);
}

// `value` into the peak, with an atomicMax only where it is above the peak just read: once
// a frame's first pixels are in, almost never.
fn fold_into_peak(value: f32) {
    if (value > bitcast<f32>(atomicLoad(&peak))) {
        atomicMax(&peak, bitcast<u32>(value));
    }
}

// A linear colour (alpha 0: background) normalised and encoded.
fn encode_texel(texel: vec4f, divisor: f32) -> u32 {
    return encode(select(output.background.rgb, normalised(texel.rgb, divisor), texel.a != 0.0));
}

// A pixel of the row (beyond its end: the row's last one read, nothing written) encoded.
fn write_pixel(pixel: vec2u, divisor: f32) {
    let texel = linear_pixel(vec2u(min(pixel.x, output.width - 1u), pixel.y));
    if (pixel.x < output.width) {
        pixels[pixel.y * output.width + pixel.x] = encode_texel(texel, divisor);
    }
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn to_pixels(@builtin(global_invocation_id) id: vec3u) {
    let divisor = peak_divisor();
    let first_x = id.x * PIXELS_PER_INVOCATION;
    for (var k = 0u; k < PIXELS_PER_INVOCATION; k++) {
        write_pixel(vec2u(first_x + k, id.y), divisor);   // the dispatch is the tile's height
    }
}

// The largest channel over the covered pixels. Each invocation scans a run of a row and
// folds it in with one atomicMax: no workgroup barriers, which are dear on a CPU.
@compute @workgroup_size(WORKGROUP_SIZE)
fn reduce_peak(@builtin(global_invocation_id) id: vec3u) {
    var largest = 0.0;
    let first_x = id.x * PIXELS_PER_INVOCATION;
    for (var k = 0u; k < PIXELS_PER_INVOCATION; k++) {
        let x = first_x + k;
        largest = max(largest, peak_share(linear_pixel(vec2u(min(x, output.width - 1u),
                                                             id.y))));
    }
    fold_into_peak(largest);
}
