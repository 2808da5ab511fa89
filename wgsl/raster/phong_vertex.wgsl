//! import common
// Phong shading lit in the render pass (phong_forward): the point, normal, colour and texture
// coordinates interpolated, the model at every pixel.
struct PhongVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} world: vec3f,
    @location(1) {{INTERPOLATE}} normal: vec3f,
    @location(2) {{INTERPOLATE}} colour: vec3f,
    @location(3) {{INTERPOLATE}} uv: vec2f,
}

@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f,
           @builtin(vertex_index) vertex: u32) -> PhongVertex {
    return PhongVertex(to_clip(position), position, normal, load_colour(vertex), load_uv(vertex));
}
