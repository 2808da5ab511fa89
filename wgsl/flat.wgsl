// Constant shading: the model once per face, at its centroid, with its geometric normal.
// The draw is non-indexed, so vertex_index walks the index buffer; the first corner of each
// face (the provoking vertex of flat interpolation) does the face's lighting.
@vertex
fn vs_main(@builtin(vertex_index) corner_index: u32) -> LitVertex {
    let corner = corner_index % 3u;
    let point = load_position(indices[corner_index]);
    var out: LitVertex;
    out.clip = to_clip(point);
    out.front = vec3f(0.0);
    out.back = vec3f(0.0);
    if (corner == 0u) {
        let p1 = load_position(indices[corner_index + 1u]);
        let p2 = load_position(indices[corner_index + 2u]);
        let centroid = (point + p1 + p2) / 3.0;
        let normal = safe_normalise(cross(p1 - point, p2 - point));
        out.front = illuminate(centroid, normal);
        if (TWO_SIDED) {
            out.back = illuminate(centroid, -normal);
        }
    }
    return out;
}
