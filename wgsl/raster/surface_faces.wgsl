//! import deferred_lighting, normalise
//! provides surface_ids
// Deferred Phong with object and face outputs: the surface target's index is each pixel's face
// in the scene's numbering, and the output pass tells its object by the
// objects' first faces (each in its material's diffuse.w), then records the object, the face
// within it and the raw depth for readback: objects' ids at 2 i and 2 i + 1, depths after all
// of them. Cheaper on lavapipe than a second target or the primitive's index.
@group({{output}}) @binding({{output.recorded}}) var<storage, read_write> attributes: array<u32>;

// (object, its first face): the last object whose first face is not beyond the pixel's.
fn surface_object(face: u32) -> vec2u {
    var object = vec2u(0u, 0u);
    for (var slot = 1u; slot < min(MATERIAL_COUNT, PICKED_MATERIALS); slot++) {
        let first = u32(materials[slot].diffuse.w);
        object = select(object, vec2u(slot, first), face >= first);
    }
    return object;
}

fn record_attributes(pixel: vec2u, face: u32, object: vec2u, depth_value: f32) {
    let index = pixel.y * output.width + pixel.x;
    let drawn = depth_value > 0.0;
    attributes[2u * index] = select(0xffffffffu, object.x, drawn);
    attributes[2u * index + 1u] = select(0xffffffffu, face - object.y, drawn);
    attributes[2u * output.width * output.height + index] = bitcast<u32>(depth_value);
}
