// Wire frame: each face draws the pixels within half a line width of its edges. Hidden
// edges are removed by the depth test, since face interiors write depth and background;
// with ALL_EDGES the interiors are discarded and nothing is depth tested.
override ALL_EDGES: bool = false;

struct WireVertex {
    @builtin(position) clip: vec4f,
    @location(0) barycentric: vec3f,
}

@vertex
fn vs_main(@builtin(vertex_index) corner_index: u32) -> WireVertex {
    let corner = corner_index % 3u;
    var out: WireVertex;
    out.clip = to_clip(load_position(indices[corner_index]));
    out.barycentric = vec3f(f32(corner == 0u), f32(corner == 1u), f32(corner == 2u));
    return out;
}

@fragment
fn fs_main(vertex: WireVertex) -> @location(0) vec4f {
    let pixels_to_edge = vertex.barycentric / max(fwidth(vertex.barycentric), vec3f(1e-12));
    let nearest = min(pixels_to_edge.x, min(pixels_to_edge.y, pixels_to_edge.z));
    if (nearest < 0.5 * frame.wire.w) {
        return vec4f(frame.wire.rgb, 1.0);
    }
    if (ALL_EDGES) {
        discard;
    }
    return vec4f(0.0);  // alpha 0: background, which the output pass paints
}
