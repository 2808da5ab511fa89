//! import common, illumination, scanline
// Gouraud shading interpolated in screen space (over triangles) or by the scan-line algorithm
// (over whole polygons): the model at each corner, the intensities weighted by scanline.wgsl.
struct ScanVertex {
    @builtin(position) clip: vec4f,
    @location(0) @interpolate(flat) pixels01: vec4f,
    @location(1) @interpolate(flat) pixels23: vec4f,
    @location(2) @interpolate(flat) projectable: f32,
    @location(3) slots: vec4f,
    @location(4) @interpolate(flat) front0: vec3f,
    @location(5) @interpolate(flat) front1: vec3f,
    @location(6) @interpolate(flat) front2: vec3f,
    @location(7) @interpolate(flat) front3: vec3f,
    @location(8) @interpolate(flat) back0: vec3f,
    @location(9) @interpolate(flat) back1: vec3f,
    @location(10) @interpolate(flat) back2: vec3f,
    @location(11) @interpolate(flat) back3: vec3f,
}

@vertex
fn vs_main(@builtin(vertex_index) corner_index: u32) -> ScanVertex {
    material = drawn_material;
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
    var front: array<vec3f, 4>;
    var back: array<vec3f, 4>;
    for (var k = 0u; k < 4u; k++) {
        let point = load_position(polygon[k]);
        let normal = safe_normalise(load_normal(polygon[k]));
        let colour = load_colour(polygon[k]);
        front[k] = illuminate(point, normal, colour);
        back[k] = vec3f(0.0);
        if (TWO_SIDED) {
            back[k] = illuminate(point, -normal, colour);
        }
    }
    out.front0 = front[0];
    out.front1 = front[1];
    out.front2 = front[2];
    out.front3 = front[3];
    out.back0 = back[0];
    out.back1 = back[1];
    out.back2 = back[2];
    out.back3 = back[3];
    return out;
}

fn shade(vertex: ScanVertex, is_front: bool) -> vec4f {
    let w = corner_weights(vertex.clip.xy, vertex.pixels01, vertex.pixels23, vertex.projectable,
                           vertex.slots);
    var colour = w.x * vertex.front0 + w.y * vertex.front1 + w.z * vertex.front2
        + w.w * vertex.front3;
    if (!is_front) {
        colour = w.x * vertex.back0 + w.y * vertex.back1 + w.z * vertex.back2 + w.w * vertex.back3;
    }
    return vec4f(colour, 1.0);
}
