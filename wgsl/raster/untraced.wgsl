//! import textures
//! provides rays
// The raster modes cast no rays: every light is seen, nothing is reflected, each pixel sees
// what the raster pass drew, and one pass lights it with every light (all folded away by
// the compiler). trace.wgsl and solids.wgsl stand in for this module in the trace mode.
fn light_visibility(point: vec3f, normal: vec3f, to_light: vec3f, distance: f32,
                    light: Light) -> vec3f {
    return vec3f(1.0);
}

fn reflected(point: vec3f, normal: vec3f, local: vec3f) -> vec3f {
    return local;
}

fn pixel_colour(point: vec3f, normal: vec3f) -> vec3f {
    return vec3f(1.0);
}

// What a pixel sees: the point, its shading normal and the colour that scales its ambient and
// diffuse colours there (the solid textures', which may also put a surface of theirs in
// place of the material).
struct Seen {
    point: vec3f,
    normal: vec3f,
    covered: bool,
    colour: vec3f,
}

fn seen_surface(object: u32, point: vec3f, normal: vec3f, covered: bool) -> Seen {
    let textured = solid_textured(point, normal);
    return Seen(point, textured.normal, covered, textured.colour);
}

fn note_loop_limit() {
}

fn unlit_share() -> f32 {
    return 1.0;
}

fn summed(pixel: vec2u, colour: vec4f) -> vec4f {
    return colour;
}

fn summed_in_full() -> bool {
    return true;
}
