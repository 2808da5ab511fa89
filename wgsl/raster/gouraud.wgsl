//! import common, illumination, lit, textures
// Gouraud shading: the model at each vertex with its vertex normal (and its solid textures
// there); colours interpolated.
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f,
           @builtin(vertex_index) vertex: u32) -> LitVertex {
    let unit_normal = safe_normalise(normal);
    let colour = load_colour(vertex);
    var out: LitVertex;
    out.clip = to_clip(position);
    // (each side's solid textures at the vertex: they may change the material and normal)
    material = drawn_material;
    let front = solid_textured(position, unit_normal);
    out.front = illuminate(position, front.normal, colour * front.colour);
    out.back = vec3f(0.0);
    if (TWO_SIDED) {
        material = drawn_material;
        let back = solid_textured(position, -unit_normal);
        out.back = illuminate(position, back.normal, colour * back.colour);
    }
    lit_texture(&out, position, unit_normal, vertex);
    return out;
}
