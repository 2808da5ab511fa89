//! import common, illumination, scanline
// Phong shading interpolated in screen space (over triangles) or by the scan-line algorithm
// (over whole polygons): the corners' points and normals weighted by scanline.wgsl, the
// normal renormalised and the model evaluated at every pixel.
struct ScanVertex {
    @builtin(position) clip: vec4f,
    @location(0) @interpolate(flat) pixels01: vec4f,
    @location(1) @interpolate(flat) pixels23: vec4f,
    @location(2) @interpolate(flat) projectable: f32,
    @location(3) slots: vec4f,
    @location(4) @interpolate(flat) point0: vec3f,
    @location(5) @interpolate(flat) point1: vec3f,
    @location(6) @interpolate(flat) point2: vec3f,
    @location(7) @interpolate(flat) point3: vec3f,
    @location(8) @interpolate(flat) normal0: vec3f,
    @location(9) @interpolate(flat) normal1: vec3f,
    @location(10) @interpolate(flat) normal2: vec3f,
    @location(11) @interpolate(flat) normal3: vec3f,
    @location(12) @interpolate(flat) colour0: vec3f,
    @location(13) @interpolate(flat) colour1: vec3f,
    @location(14) @interpolate(flat) colour2: vec3f,
    @location(15) @interpolate(flat) colour3: vec3f,
}

@vertex
fn vs_main(@builtin(vertex_index) corner_index: u32) -> ScanVertex {
    var out: ScanVertex;
    let vertex = indices[corner_index];
    let polygon = polygons[corner_index / 3u];
    out.clip = to_clip(load_position(vertex));
    out.slots = corner_slot(polygon, vertex);
    if (corner_index % 3u != 0u) {
        return out;  // only the provoking vertex's flat outputs are used
    }
    let corners = polygon_corners(polygon);
    out.pixels01 = corners.pixels01;
    out.pixels23 = corners.pixels23;
    out.projectable = corners.projectable;
    out.point0 = load_position(polygon.x);
    out.point1 = load_position(polygon.y);
    out.point2 = load_position(polygon.z);
    out.point3 = load_position(polygon.w);
    out.normal0 = safe_normalise(load_normal(polygon.x));
    out.normal1 = safe_normalise(load_normal(polygon.y));
    out.normal2 = safe_normalise(load_normal(polygon.z));
    out.normal3 = safe_normalise(load_normal(polygon.w));
    out.colour0 = load_colour(polygon.x);
    out.colour1 = load_colour(polygon.y);
    out.colour2 = load_colour(polygon.z);
    out.colour3 = load_colour(polygon.w);
    return out;
}

fn shade(vertex: ScanVertex, is_front: bool) -> vec4f {
    let w = corner_weights(vertex.clip.xy, vertex.pixels01, vertex.pixels23, vertex.projectable,
                           vertex.slots);
    let point = w.x * vertex.point0 + w.y * vertex.point1 + w.z * vertex.point2
        + w.w * vertex.point3;
    let normal = safe_normalise(w.x * vertex.normal0 + w.y * vertex.normal1
                                + w.z * vertex.normal2 + w.w * vertex.normal3);
    let colour = w.x * vertex.colour0 + w.y * vertex.colour1 + w.z * vertex.colour2
        + w.w * vertex.colour3;
    return vec4f(illuminate(point, select(-normal, normal, is_front), colour), 1.0);
}
