//! import common, illumination, phong_vertex, textures
// Phong shading lit in the render pass, where the point must be the interpolated one
// (screen-space interpolation, which depth cannot give back).
fn shade(vertex: PhongVertex, is_front: bool) -> vec4f {
    let textured = solid_textured(vertex.world, facing(vertex.normal, is_front));
    let colour = vertex.colour * texture_colour(vertex.uv) * textured.colour;
    return vec4f(illuminate(vertex.world, textured.normal, colour), 1.0);
}
