// Phong shading: normals interpolated and renormalised, the model at every pixel. Lit here
// (phong_forward) or, with perspective interpolation, in the output pass (phong_deferred).
struct PhongVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} world: vec3f,
    @location(1) {{INTERPOLATE}} normal: vec3f,
    @location(2) @interpolate(flat) object_index: u32,
    @location(3) {{INTERPOLATE}} colour: vec3f,
    @location(4) {{INTERPOLATE}} uv: vec2f,
    @location(5) @interpolate(flat) face: u32,   // vs_faces': the face in the scene
}

// Each draw's first instance is its object's index, which selects the material.
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f,
           @builtin(instance_index) object_index: u32,
           @builtin(vertex_index) vertex: u32) -> PhongVertex {
    var out: PhongVertex;
    out.clip = to_clip(position);
    out.world = position;
    out.normal = normal;
    out.object_index = object_index;
    out.colour = load_colour(vertex);
    out.uv = load_uv(vertex);
    return out;
}

// With object and face outputs deferred Phong draws flat mode's vertices (each face's first
// corner a vertex of its own, its provoking vertex), which carry their face in the scene's
// numbering: flat interpolation hands it to every pixel of the face.
@vertex
fn vs_faces(@location(0) position: vec3f, @location(1) normal: vec3f,
            @location(2) face: u32, @builtin(instance_index) object_index: u32) -> PhongVertex {
    var out: PhongVertex;
    out.clip = to_clip(position);
    out.world = position;
    out.normal = normal;
    out.object_index = object_index;
    out.face = face;
    return out;
}

// The unit normal on the side that faces the viewer.
fn facing_normal(vertex: PhongVertex, is_front: bool) -> vec3f {
    let normal = safe_normalise(vertex.normal);
    return select(-normal, normal, is_front);
}
