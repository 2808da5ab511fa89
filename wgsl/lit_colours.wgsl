// The output pass's source after deferred lighting lit a frame to find its peak (and after
// the trace mode summed its groups of lights): the linear colour it left, 16-bit floats in a
// buffer. (Into an rgba16float storage texture, lavapipe took 13.4 ms to light a 1024x1024
// frame's covered runs and 5.7 ms to clear the others, against 10.3 and 4.1 into a buffer.)
@group(0) @binding(1) var<storage, read> lit_colours: array<vec2u>;

fn linear_pixel(pixel: vec2u) -> vec4f {
    let packed = lit_colours[pixel.y * output.width + pixel.x];
    return vec4f(unpack2x16float(packed.x), unpack2x16float(packed.y));
}
