//! import common, illumination, lit, textures
// Constant shading: the model once per face, at its centroid, with its geometric normal.
// Each face has a vertex of its own as its first corner, the provoking vertex of flat
// interpolation, which carries the face's centroid and normal; the face's other corners are
// the mesh's shared vertices, which carry a zero normal and whose colours are not used.
// With vertex colours, `colours` holds each of these vertices' colour: the provoking ones
// their polygon's mean colour.
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) centroid: vec3f,
           @location(2) face_normal: vec3f, @builtin(vertex_index) vertex: u32) -> LitVertex {
    let colour = load_colour(vertex);
    var out: LitVertex;
    out.clip = to_clip(position);
    // Every vertex lights, branch-free: under a branch lavapipe lit the provoking vertices
    // more slowly than it lights them all (see normalise.wgsl).
    // (each side's solid textures at the centroid: they may change the material and normal)
    material = drawn_material;
    let front = solid_textured(centroid, face_normal);
    out.front = illuminate(centroid, front.normal, colour * front.colour);
    out.back = vec3f(0.0);
    if (TWO_SIDED) {
        material = drawn_material;
        let back = solid_textured(centroid, -face_normal);
        out.back = illuminate(centroid, back.normal, colour * back.colour);
    }
    lit_texture(&out, centroid, face_normal, vertex);
    return out;
}
