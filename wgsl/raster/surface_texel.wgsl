// Deferred Phong's surface texel (rg32uint, 8 bytes a pixel: half the memory that lighting
// reads back of rgba32float's): x the unit normal in octahedral form, 16 bits a coordinate
// (within 5e-5 radians, against 5e-4 for 16-bit floats), y the object or face index, its top
// bit set where the normal is zero (a degenerate normal stays zero, as it does in the other
// modes).
const ZERO_NORMAL: u32 = 0x80000000u;

fn signs(v: vec2f) -> vec2f {
    return select(vec2f(-1.0), vec2f(1.0), v >= vec2f(0.0));
}

fn surface_texel(normal: vec3f, index: u32) -> vec4u {
    let flat = normal.xy / max(abs(normal.x) + abs(normal.y) + abs(normal.z), 1e-30);
    let folded = select((1.0 - abs(flat.yx)) * signs(flat), flat, normal.z >= 0.0);
    return vec4u(pack2x16unorm(folded * 0.5 + 0.5),
                 index | select(0u, ZERO_NORMAL, dot(normal, normal) == 0.0), 0u, 0u);
}

fn surface_normal(texel: vec4u) -> vec3f {
    let flat = unpack2x16unorm(texel.x) * 2.0 - 1.0;
    let z = 1.0 - abs(flat.x) - abs(flat.y);
    let unfolded = select((1.0 - abs(flat.yx)) * signs(flat), flat, z >= 0.0);
    return select(normalize(vec3f(unfolded, z)), vec3f(0.0), (texel.y & ZERO_NORMAL) != 0u);
}

fn surface_index(texel: vec4u) -> u32 {
    return texel.y & ~ZERO_NORMAL;
}
