//! provides surface_ids
// Deferred Phong's surface target holds each pixel's object index.
fn surface_object(index: u32) -> vec2u {
    return vec2u(index, 0u);
}

fn record_attributes(pixel: vec2u, index: u32, object: vec2u, depth_value: f32) {}
