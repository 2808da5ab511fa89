// Gouraud shading by the notes' scan-line algorithm, over whole polygons (up to 4 corners):
// the model at each corner; intensities interpolated down the polygon's edges to the scan
// line (Ia, Ib), then along the scan line between them (Ip), all in screen space. For a
// triangle this is screen-space interpolation; for a quad it depends on the quad's
// orientation in the picture (the notes' problem 4).
@group(1) @binding(0) var<storage, read> normals: array<f32>;
@group(1) @binding(1) var<storage, read> polygons: array<vec4u>;  // a face's polygon corners

struct ScanVertex {
    @builtin(position) clip: vec4f,
    @location(0) @interpolate(flat) corners01: vec4f,  // screen x y of corners 0 and 1
    @location(1) @interpolate(flat) corners23: vec4f,
    @location(2) @interpolate(flat) front0: vec3f,
    @location(3) @interpolate(flat) front1: vec3f,
    @location(4) @interpolate(flat) front2: vec3f,
    @location(5) @interpolate(flat) front3: vec3f,
    @location(6) @interpolate(flat) back0: vec3f,
    @location(7) @interpolate(flat) back1: vec3f,
    @location(8) @interpolate(flat) back2: vec3f,
    @location(9) @interpolate(flat) back3: vec3f,
}

fn load_normal(vertex: u32) -> vec3f {
    return vec3f(normals[3u * vertex], normals[3u * vertex + 1u], normals[3u * vertex + 2u]);
}

// Pixel coordinates (x right, y down) of a world point in front of the eye.
fn to_pixel(world: vec3f) -> vec2f {
    let clip = to_clip(world);
    let ndc = clip.xy / clip.w;
    return vec2f((ndc.x + 1.0) * 0.5 * frame.viewport.x, (1.0 - ndc.y) * 0.5 * frame.viewport.y);
}

@vertex
fn vs_main(@builtin(vertex_index) corner_index: u32) -> ScanVertex {
    var out: ScanVertex;
    out.clip = to_clip(load_position(indices[corner_index]));
    if (corner_index % 3u != 0u) {
        return out;  // only the provoking vertex's flat outputs are used
    }
    let polygon = polygons[corner_index / 3u];
    var pixels: array<vec2f, 4>;
    var front: array<vec3f, 4>;
    var back: array<vec3f, 4>;
    for (var k = 0u; k < 4u; k++) {
        let point = load_position(polygon[k]);
        let normal = safe_normalise(load_normal(polygon[k]));
        pixels[k] = to_pixel(point);
        front[k] = illuminate(point, normal);
        back[k] = vec3f(0.0);
        if (TWO_SIDED) {
            back[k] = illuminate(point, -normal);
        }
    }
    out.corners01 = vec4f(pixels[0], pixels[1]);
    out.corners23 = vec4f(pixels[2], pixels[3]);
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

fn scanline(pixel: vec2f, corners: array<vec2f, 4>, intensities: array<vec3f, 4>) -> vec3f {
    var xa = 3.0e38;
    var xb = -3.0e38;
    var ia = intensities[0];
    var ib = intensities[0];
    for (var edge = 0u; edge < 4u; edge++) {
        let next = (edge + 1u) % 4u;
        let a = corners[edge];
        let b = corners[next];
        if (a.y == b.y || pixel.y < min(a.y, b.y) || pixel.y > max(a.y, b.y)) {
            continue;
        }
        let t = (pixel.y - a.y) / (b.y - a.y);
        let x = mix(a.x, b.x, t);
        let intensity = mix(intensities[edge], intensities[next], t);
        if (x < xa) {
            xa = x;
            ia = intensity;
        }
        if (x > xb) {
            xb = x;
            ib = intensity;
        }
    }
    if (xb <= xa) {
        return ia;
    }
    // The notes: Ip = Ib - (Ib - Ia)(Xb - Xp)/(Xb - Xa)
    return ib - (ib - ia) * clamp((xb - pixel.x) / (xb - xa), 0.0, 1.0);
}

@fragment
fn fs_main(vertex: ScanVertex, @builtin(front_facing) is_front: bool) -> @location(0) vec4f {
    let corners = array<vec2f, 4>(vertex.corners01.xy, vertex.corners01.zw,
                                  vertex.corners23.xy, vertex.corners23.zw);
    var intensities = array<vec3f, 4>(vertex.front0, vertex.front1, vertex.front2, vertex.front3);
    if (!is_front) {
        intensities = array<vec3f, 4>(vertex.back0, vertex.back1, vertex.back2, vertex.back3);
    }
    return vec4f(scanline(vertex.clip.xy, corners, intensities), 1.0);  // clip.xy: the pixel
}
