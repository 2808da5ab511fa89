//! import common
// Wire frame: the polygons' edges, 1.5 pixels wide (frame.wire.w). Each face draws, inside
// itself, the pixels within half a line of those of its three edges that are polygon edges
// (not the diagonals of a polygon's fan). Where an edge has faces on one side of it only in
// the picture (a boundary, a silhouette) its outer half would be missing, so those edges also
// get a band of their own in screen space. Hidden edges are removed by depth: the faces write
// depth and paint their interiors as background; the bands are depth tested against them.
// With ALL_EDGES the interiors are discarded and nothing is depth tested.
override ALL_EDGES: bool = false;
// Drawn into the picture's own target (no output pass to paint the background): the
// interiors are the background colour.
override PICTURE: bool = false;

@group({{edges}}) @binding({{edges.bands}}) var<storage, read> banded_edges: array<vec2u>;

struct WireVertex {
    @builtin(position) clip: vec4f,
    @location(0) barycentric: vec3f,
    @location(1) @interpolate(flat) drawn: u32,
}

// Each face's corners are vertices of their own (vertex buffers: llvmpipe fetches them whole,
// where it reads storage buffers lane by lane), each with its corner k (bits 0-1) and its
// face's drawn edges (bit 2 + k: the edge opposite corner k is a polygon edge).
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) corner_edges: u32) -> WireVertex {
    let corner = corner_edges & 3u;
    var out: WireVertex;
    out.clip = to_clip(position);
    out.barycentric = vec3f(f32(corner == 0u), f32(corner == 1u), f32(corner == 2u));
    out.drawn = corner_edges >> 2u;
    return out;
}

@fragment
fn fs_main(vertex: WireVertex) -> @location(0) vec4f {
    let undrawn = vec3f(f32((vertex.drawn & 1u) == 0u), f32((vertex.drawn & 2u) == 0u),
                        f32((vertex.drawn & 4u) == 0u)) * 1e30;
    let pixels_to_edge = vertex.barycentric / max(fwidth(vertex.barycentric), vec3f(1e-12))
        + undrawn;
    let nearest = min(pixels_to_edge.x, min(pixels_to_edge.y, pixels_to_edge.z));
    if (nearest < 0.5 * frame.wire.w) {
        return vec4f(frame.wire.rgb, 1.0);
    }
    if (ALL_EDGES) {
        discard;
    }
    // alpha 0: background, which the output pass paints
    return select(vec4f(0.0), vec4f(frame.background.rgb, 1.0), PICTURE);
}

// Six vertices a band: two triangles from one end of the edge to the other, with square caps
// half a line long, so that bands meet the faces' lines without gaps at the corners.
@vertex
fn band_vertex(@builtin(vertex_index) index: u32) -> @builtin(position) vec4f {
    let edge = banded_edges[index / 6u];
    let corner = index % 6u;
    let at_end = corner == 1u || corner == 2u || corner == 4u;
    let side = select(-1.0, 1.0, corner == 2u || corner == 4u || corner == 5u);
    var a = to_clip(load_position(edge.x));
    var b = to_clip(load_position(edge.y));
    // Cut the edge at the near plane (where w = z, since depth is near / w), so that an edge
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
    let end = select(a, b, at_end);
    let offset = (side * across + select(-along, along, at_end)) * 0.5 * frame.wire.w;
    return vec4f(end.xy + offset / half_viewport * end.w, end.z, end.w);
}

@fragment
fn band_fragment() -> @location(0) vec4f {
    return vec4f(frame.wire.rgb, 1.0);
}
