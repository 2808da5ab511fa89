//! provides lit
// Flat and Gouraud shading: the model is evaluated in the vertex stage and the colour
// interpolated; `back` is the colour of the face's other side for two-sided meshes.
// (lit_texture.wgsl stands in for this module where the scene has textures.)
struct LitVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} front: vec3f,
    @location(1) {{INTERPOLATE}} back: vec3f,
}

fn shade(vertex: LitVertex, is_front: bool) -> vec4f {
    return vec4f(select(vertex.back, vertex.front, is_front), 1.0);
}

fn lit_texture(out: ptr<function, LitVertex>, point: vec3f, normal: vec3f, vertex: u32) {}
