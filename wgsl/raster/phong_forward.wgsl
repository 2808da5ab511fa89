//! import common, illumination, phong_vertex
// Phong shading lit in the render pass, where the point must be the interpolated one
// (screen-space interpolation, which depth cannot give back).
fn shade(vertex: PhongVertex, is_front: bool) -> vec4f {
    let colour = vertex.colour * texture_colour(vertex.uv);
    return vec4f(illuminate(vertex.world, facing(vertex.normal, is_front), colour), 1.0);
}
