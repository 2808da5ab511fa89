//! import common, illumination
// The attribute pass, drawn only for outputs beyond colour: each pixel's depth, its object's
// index and the face's index within the object, and the normal as the mode shades it (the
// interpolated vertex normal, or for constant shading the polygon's, which flat mode's
// provoking vertices carry), on the side that faces the viewer. Every shading mode draws the
// same triangles from the same positions, so depth and ids are the same in every mode.
struct AttributeVertex {
    @builtin(position) clip: vec4f,
    @location(0) {{INTERPOLATE}} normal: vec3f,
    @location(1) @interpolate(flat) object_index: u32,
}

// Each draw is one object, its first instance the object's index.
@vertex
fn vs_main(@location(0) position: vec3f, @location(1) normal: vec3f,
           @builtin(instance_index) object_index: u32) -> AttributeVertex {
    return AttributeVertex(to_clip(position), normal, object_index);
}

// A draw's primitives are numbered from 0: the face's index within its object.
@fragment
fn fs_ids(vertex: AttributeVertex, @builtin(primitive_index) face: u32) -> @location(0) vec2i {
    return vec2i(i32(vertex.object_index), i32(face));
}

struct Surface {
    @location(0) ids: vec2i,
    @location(1) normal: vec4f,
}

@fragment
fn fs_surface(vertex: AttributeVertex, @builtin(primitive_index) face: u32,
              @builtin(front_facing) is_front: bool) -> Surface {
    let normal = safe_normalise(vertex.normal);
    return Surface(vec2i(i32(vertex.object_index), i32(face)),
                   vec4f(select(-normal, normal, is_front), 0.0));
}
