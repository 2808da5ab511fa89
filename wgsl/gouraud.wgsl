// Gouraud shading: the model at each vertex with its vertex normal; colours interpolated.
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f) -> LitVertex {
    let unit_normal = safe_normalise(normal);
    var out: LitVertex;
    out.clip = to_clip(position);
    out.front = illuminate(position, unit_normal);
    out.back = vec3f(0.0);
    if (TWO_SIDED) {
        out.back = illuminate(position, -unit_normal);
    }
    return out;
}
