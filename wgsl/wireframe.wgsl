// Wire frame: each polygon edge drawn as a band of the line width around it, in screen space,
// so that outlines and silhouettes are as wide as edges between faces. Hidden edges are
// removed by depth: the faces are drawn first, into depth only and pushed back by a little
// more than their depth changes across half a line (a slope-scaled depth bias), then the
// bands are depth tested against them. With ALL_EDGES nothing is depth tested.
@group(1) @binding(0) var<storage, read> edges: array<vec2u>;

// The faces, into depth only.
@vertex
fn face_vertex(@builtin(vertex_index) corner_index: u32) -> @builtin(position) vec4f {
    return to_clip(load_position(indices[corner_index]));
}

@fragment
fn face_fragment() -> @location(0) vec4f {
    return vec4f(0.0);  // not written: the colour target's write mask is empty
}

// Six vertices an edge: two triangles of the band from one end to the other, with square
// caps half a line long, so that edges meet without gaps at the corners.
@vertex
fn edge_vertex(@builtin(vertex_index) index: u32) -> @builtin(position) vec4f {
    let edge = edges[index / 6u];
    let corner = index % 6u;
    let at_end = corner == 1u || corner == 2u || corner == 4u;
    let side = select(-1.0, 1.0, corner == 2u || corner == 4u || corner == 5u);
    var a = to_clip(load_position(edge.x));
    var b = to_clip(load_position(edge.y));
    // Clip the edge to the near plane (where w = z: depth is near / w), so that an edge
    // reaching behind the eye is drawn up to the eye's plane, not through it.
    let near = a.z;
    if (a.w < near && b.w < near) {
        return vec4f(0.0, 0.0, 0.0, 1.0);  // wholly behind: a degenerate band
    }
    if (a.w < near) {
        a = mix(a, b, (near - a.w) / (b.w - a.w));
    }
    if (b.w < near) {
        b = mix(b, a, (near - b.w) / (a.w - b.w));
    }
    let half_viewport = 0.5 * frame.viewport.xy;
    let pixel_a = a.xy / a.w * half_viewport;
    let pixel_b = b.xy / b.w * half_viewport;
    let span = pixel_b - pixel_a;
    let along = select(vec2f(1.0, 0.0), span / length(span), dot(span, span) > 0.0);
    let across = vec2f(-along.y, along.x);
    let half_width = 0.5 * frame.wire.w;
    let end = select(a, b, at_end);
    let offset = (side * across + select(-along, along, at_end)) * half_width;
    return vec4f(end.xy + offset / half_viewport * end.w, end.z, end.w);
}

@fragment
fn edge_fragment() -> @location(0) vec4f {
    return vec4f(frame.wire.rgb, 1.0);
}
