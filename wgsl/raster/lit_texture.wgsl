//! import common
//! provides lit
// Flat and Gouraud shading with textures (lit_colour.wgsl's stand-in). The vertex also
// lights the surface as if black (`*_dark`: what no surface colour scales, the highlight),
// and each pixel takes dark + texture * (lit - dark): the model with the surface colour
// scaled by the texel, as OpenGL modulates a texture with the specular colour kept apart.
struct LitVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} front: vec3f,
    @location(1) {{INTERPOLATE}} back: vec3f,
    @location(2) {{INTERPOLATE}} front_dark: vec3f,
    @location(3) {{INTERPOLATE}} back_dark: vec3f,
    @location(4) @interpolate(perspective) uv: vec2f,
}

fn shade(vertex: LitVertex, is_front: bool) -> vec4f {
    let lit = select(vertex.back, vertex.front, is_front);
    let dark = select(vertex.back_dark, vertex.front_dark, is_front);
    return vec4f(dark + texture_colour(vertex.uv) * (lit - dark), 1.0);
}

// The dark colours and texture coordinates of a vertex.
fn lit_texture(out: ptr<function, LitVertex>, point: vec3f, normal: vec3f, vertex: u32) {
    (*out).front_dark = illuminate(point, normal, vec3f(0.0));
    if (TWO_SIDED) {
        (*out).back_dark = illuminate(point, -normal, vec3f(0.0));
    }
    (*out).uv = load_uv(vertex);
}
