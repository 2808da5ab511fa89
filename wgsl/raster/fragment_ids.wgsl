// With object or face outputs the colour pass also leaves each pixel's object index (kept in
// its material's ambient.w) and face index (its primitive's: each object is one draw, whose
// primitives are numbered from 0). Needs WGSL's primitive_index extension.
struct ShadedWithIds {
    @location(0) colour: {{SHADED}},
    @location(1) ids: vec2i,
}

@fragment
fn fs_ids(vertex: {{VARYINGS}}, @builtin(front_facing) is_front: bool,
          @builtin(primitive_index) face: u32) -> ShadedWithIds {
    material = drawn_material;
    return ShadedWithIds(shade(vertex, is_front), vec2i(i32(material.ambient.w), i32(face)));
}
