// The output pass's source for deferred Phong shading: the model at each covered pixel, from
// the unit normal and object index + 1 that phong_deferred.wgsl left in the surface target,
// at the world point that the pixel's depth puts under its centre.
@group(0) @binding(1) var surface: texture_storage_2d<rgba32float, read>;
@group(0) @binding(4) var depth: texture_depth_2d;
@group(1) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(1) var<uniform> lights: array<Light, {{LIGHT_CAPACITY}}>;
// A uniform array, not a storage one: llvmpipe reads storage buffers one lane at a time.
@group(1) @binding(2) var<uniform> materials: array<Material, MATERIAL_COUNT>;
const MATERIAL_COUNT: u32 = {{MATERIAL_COUNT}}u;

// The covered pixel's material, which illuminate() reads.
var<private> material: Material;

fn world_point(pixel: vec2u) -> vec3f {
    let centre = vec2f(pixel) + frame.viewport.zw + 0.5;
    let world = frame.pixel_to_world * vec4f(centre, textureLoad(depth, pixel, 0), 1.0);
    return world.xyz / world.w;
}

// Branch-free (see normalise.wgsl): background is lit too, as nonsense, and then dropped.
fn linear_pixel(pixel: vec2u) -> vec4f {
    let texel = textureLoad(surface, pixel);
    // With one material the index is a constant, and the load a uniform one, not a gather.
    material = materials[select(max(u32(texel.a), 1u) - 1u, 0u, MATERIAL_COUNT == 1u)];
    let colour = illuminate(world_point(pixel), texel.xyz);
    return select(vec4f(0.0), vec4f(colour, 1.0), texel.a != 0.0);
}
