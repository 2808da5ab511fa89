//! provides lighting_bindings
// Bindings shared by every shading mode. The structs are generated from the numpy
// layouts in wgshade/gpu/layout.py, so the Python and WGSL sides cannot drift apart.
{{STRUCTS}}

// Lights and the material are uniforms (cheap loads on a CPU); the light array is sized for
// the pipeline's light count, and the material is chosen per draw by a dynamic offset.
@group({{scene}}) @binding({{scene.frame}}) var<uniform> frame: Frame;
@group({{scene}}) @binding({{scene.lights}}) var<uniform> lights: array<Light, {{LIGHT_CAPACITY}}>;
@group({{scene}}) @binding({{scene.material}}) var<uniform> drawn_material: Material;
// The material illuminate() reads: the drawn object's (each entry point begins with
// `material = drawn_material`), or a solid texture's surface put in its place (textures.wgsl).
var<private> material: Material;
@group({{scene}}) @binding({{scene.positions}}) var<storage, read> positions: array<f32>;
@group({{scene}}) @binding({{scene.indices}}) var<storage, read> indices: array<u32>;
// Each vertex's own colour (a mesh's vertex colours, 1 where a mesh has none), read only by
// the pipelines of scenes that have some: elsewhere load_colour() folds to white.
@group({{scene}}) @binding({{scene.colours}}) var<storage, read> colours: array<f32>;
override COLOURED: bool = false;
// Texture coordinates and the object's texture, read only by the pipelines of scenes that
// have textures (the texture already in WebGPU's convention: v = 0 at the image's top row).
@group({{scene}}) @binding({{scene.uvs}}) var<storage, read> uvs: array<f32>;
// cos^n tabulated per object (illumination.power_table), read only with `power table`.
@group({{scene}}) @binding({{scene.power_table}}) var<storage, read> power_table: array<f32>;
// Rayshade's noise tables and the scene's solid textures (wgshade/gpu/solid_textures.py).
@group({{scene}}) @binding({{scene.solid_textures}}) var<storage, read> solid_textures: array<f32>;
// Its first TEXTURE_HEAD_FLOATS again, where llvmpipe gathers them at once (textures.wgsl).
@group({{scene}}) @binding({{scene.texture_head}}) var<uniform> texture_head: array<vec4f, {{TEXTURE_HEAD_WORDS}}>;
@group({{texture}}) @binding({{texture.texture}}) var surface_texture: texture_2d<f32>;
@group({{texture}}) @binding({{texture.sampler}}) var surface_sampler: sampler;
override TEXTURED: bool = false;

// Open meshes are drawn without culling and lit on the side that faces the viewer.
override TWO_SIDED: bool = true;

fn load_position(vertex: u32) -> vec3f {
    return vec3f(positions[3u * vertex], positions[3u * vertex + 1u], positions[3u * vertex + 2u]);
}

fn to_clip(world: vec3f) -> vec4f {
    return frame.view_proj * vec4f(world, 1.0);
}

fn load_uv(vertex: u32) -> vec2f {
    if (TEXTURED) {
        return vec2f(uvs[2u * vertex], uvs[2u * vertex + 1u]);
    }
    return vec2f(0.0);
}

// The texture's colour at `uv` (fragment stage only), 1 without textures.
fn texture_colour(uv: vec2f) -> vec3f {
    if (TEXTURED) {
        return textureSample(surface_texture, surface_sampler, uv).rgb;
    }
    return vec3f(1.0);
}

fn load_colour(vertex: u32) -> vec3f {
    if (COLOURED) {
        return vec3f(colours[3u * vertex], colours[3u * vertex + 1u], colours[3u * vertex + 2u]);
    }
    return vec3f(1.0);
}
