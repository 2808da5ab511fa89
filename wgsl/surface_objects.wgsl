// Deferred Phong's surface target holds each pixel's object index in w.
fn surface_object(w: f32) -> vec2u {
    return vec2u(u32(max(w, 0.0)), 0u);
}

fn record_attributes(pixel: vec2u, w: f32, object: vec2u, depth_value: f32) {}
