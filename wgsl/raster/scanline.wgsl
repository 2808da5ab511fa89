//! import common
// Screen-space and scan-line interpolation over whole polygons (up to 4 corners), shared by
// Gouraud (which interpolates the corners' intensities) and Phong (their points and normals).
// The notes' scan-line algorithm: values interpolated down the polygon's edges to the scan
// line (Ia, Ib), then along it (Ip), all in screen space. For a triangle this is plain
// screen-space interpolation; for a quad it depends on the quad's orientation in the picture
// (the notes' problem 4). The weights come from the polygon's own projected corners, never
// from the rasteriser's clipped pieces of it, so that clipping and tiling change nothing.
@group({{polygons}}) @binding({{polygons.normals}}) var<storage, read> normals: array<f32>;
@group({{polygons}}) @binding({{polygons.polygons}}) var<storage, read> polygons: array<vec4u>;  // a face's polygon corners

fn load_normal(vertex: u32) -> vec3f {
    return vec3f(normals[3u * vertex], normals[3u * vertex + 1u], normals[3u * vertex + 2u]);
}

// Pixel coordinates (x right, y down) of the target, of a clip-space point in front of the eye.
fn clip_to_pixel(clip: vec4f) -> vec2f {
    let ndc = clip.xy / clip.w;
    return vec2f((ndc.x + 1.0) * 0.5 * frame.viewport.x, (1.0 - ndc.y) * 0.5 * frame.viewport.y);
}

// Each vertex's own corner of its polygon as a one-hot vector: interpolated perspective-correct
// by the rasteriser, it gives the weights of a polygon that has no screen-space projection.
fn corner_slot(polygon: vec4u, vertex: u32) -> vec4f {
    let first = select(select(select(3u, 2u, polygon.z == vertex), 1u, polygon.y == vertex),
                       0u, polygon.x == vertex);
    return vec4f(f32(first == 0u), f32(first == 1u), f32(first == 2u), f32(first == 3u));
}

// The weights of the polygon's corners at `pixel`: Ip = Ib - (Ib - Ia)(Xb - Xp)/(Xb - Xa),
// with Ia, Ib interpolated down the edges that the scan line crosses.
fn scanline_weights(pixel: vec2f, corners: array<vec2f, 4>) -> vec4f {
    var xa = 3.0e38;
    var xb = -3.0e38;
    var wa = vec4f(1.0, 0.0, 0.0, 0.0);
    var wb = wa;
    for (var edge = 0u; edge < 4u; edge++) {
        let next = (edge + 1u) % 4u;
        let a = corners[edge];
        let b = corners[next];
        if (a.y == b.y || pixel.y < min(a.y, b.y) || pixel.y > max(a.y, b.y)) {
            continue;
        }
        let t = (pixel.y - a.y) / (b.y - a.y);
        let x = mix(a.x, b.x, t);
        var weights = vec4f(0.0);
        weights[edge] = 1.0 - t;
        weights[next] += t;
        if (x < xa) {
            xa = x;
            wa = weights;
        }
        if (x > xb) {
            xb = x;
            wb = weights;
        }
    }
    if (xb <= xa) {
        return wa;
    }
    let s = clamp((xb - pixel.x) / (xb - xa), 0.0, 1.0);
    return (1.0 - s) * wb + s * wa;
}

// A polygon's corners as the vertex stage hands them on: their pixels, and whether all lie in
// front of the eye (else the polygon has no screen-space projection and is interpolated
// perspective-correct: the one-hot corner slots, which the rasteriser interpolates).
struct PolygonCorners {
    pixels01: vec4f,
    pixels23: vec4f,
    projectable: f32,
}

fn polygon_corners(polygon: vec4u) -> PolygonCorners {
    var out: PolygonCorners;
    var pixels: array<vec2f, 4>;
    var in_front = true;
    for (var k = 0u; k < 4u; k++) {
        let clip = to_clip(load_position(polygon[k]));
        in_front = in_front && clip.w > 0.0;
        pixels[k] = clip_to_pixel(clip);
    }
    out.pixels01 = vec4f(pixels[0], pixels[1]);
    out.pixels23 = vec4f(pixels[2], pixels[3]);
    out.projectable = f32(in_front);
    return out;
}

fn corner_weights(pixel: vec2f, pixels01: vec4f, pixels23: vec4f, projectable: f32,
                  slots: vec4f) -> vec4f {
    let corners = array<vec2f, 4>(pixels01.xy, pixels01.zw, pixels23.xy, pixels23.zw);
    if (projectable == 0.0) {
        return slots / max(dot(slots, vec4f(1.0)), 1e-30);
    }
    return scanline_weights(pixel, corners);
}
