// The output pass: linear colour from the render target to rgba8 pixels in a buffer that
// is mapped for readback. Alpha 0 in the target marks background, which is painted with
// the background colour and takes no part in normalisation.
{{STRUCTS}}

@group(0) @binding(0) var<uniform> output: Output;
@group(0) @binding(1) var linear_colour: texture_2d<f32>;
@group(0) @binding(2) var<storage, read_write> pixels: array<u32>;

const PIXELS_PER_INVOCATION: u32 = 4u;

// Pipeline constants, so that each variant compiles to straight code.
override NORMALISE_MODE: u32 = 0u;  // NORMALISE_MODE_IDS in wgshade/renderer.py
override APPLY_GAMMA: bool = false;
const NORMALISE_MAX: u32 = 2u;

// Linear colour brought into range before encoding (which saturates what is left over).
fn normalised(colour: vec3f) -> vec3f {
    if (NORMALISE_MODE == NORMALISE_MAX) {
        let largest = max(colour.r, max(colour.g, colour.b));
        return colour / max(largest, 1.0);
    }
    return colour / output.divisor;
}

fn encode(colour: vec3f) -> u32 {
    var value = saturate(colour);
    if (APPLY_GAMMA) {
        value = pow(value, vec3f(output.inverse_gamma));
    }
    return pack4x8unorm(vec4f(value, 1.0));
}

@compute @workgroup_size(64)
fn to_pixels(@builtin(global_invocation_id) id: vec3u) {
    let y = id.y;
    let first_x = id.x * PIXELS_PER_INVOCATION;
    for (var k = 0u; k < PIXELS_PER_INVOCATION; k++) {
        let x = first_x + k;
        if (x >= output.width || y >= output.height) {
            return;
        }
        let texel = textureLoad(linear_colour, vec2u(x, y), 0);
        let colour = select(output.background.rgb, normalised(texel.rgb), texel.a != 0.0);
        pixels[y * output.width + x] = encode(colour);
    }
}
