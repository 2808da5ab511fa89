// Phong shading: normals interpolated and renormalised, the model at every pixel.
struct PhongVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} world: vec3f,
    @location(1) {{INTERPOLATE}} normal: vec3f,
}

@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f) -> PhongVertex {
    var out: PhongVertex;
    out.clip = to_clip(position);
    out.world = position;
    out.normal = normal;
    return out;
}

@fragment
fn fs_main(vertex: PhongVertex, @builtin(front_facing) is_front: bool) -> @location(0) vec4f {
    var normal = safe_normalise(vertex.normal);
    if (!is_front) {
        normal = -normal;
    }
    return vec4f(illuminate(vertex.world, normal), 1.0);
}
