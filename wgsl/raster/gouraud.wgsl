//! import common, illumination, lit
// Gouraud shading: the model at each vertex with its vertex normal; colours interpolated.
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f,
           @builtin(vertex_index) vertex: u32) -> LitVertex {
    let unit_normal = safe_normalise(normal);
    let colour = load_colour(vertex);
    var out: LitVertex;
    out.clip = to_clip(position);
    out.front = illuminate(position, unit_normal, colour);
    out.back = vec3f(0.0);
    if (TWO_SIDED) {
        out.back = illuminate(position, -unit_normal, colour);
    }
    lit_texture(&out, position, unit_normal, vertex);
    return out;
}
