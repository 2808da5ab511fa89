// Bindings shared by every shading mode. The structs are generated from the numpy
// layouts in wgshade/layout.py, so the Python and WGSL sides cannot drift apart.
{{STRUCTS}}

// Lights and the material are uniforms (cheap loads on a CPU); the light array is sized for
// the pipeline's light count, and the material is chosen per draw by a dynamic offset.
@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<uniform> lights: array<Light, {{LIGHT_CAPACITY}}>;
@group(0) @binding(2) var<uniform> material: Material;
@group(0) @binding(3) var<storage, read> positions: array<f32>;
@group(0) @binding(4) var<storage, read> indices: array<u32>;

// Open meshes are drawn without culling and lit on the side that faces the viewer.
override TWO_SIDED: bool = true;

fn load_position(vertex: u32) -> vec3f {
    return vec3f(positions[3u * vertex], positions[3u * vertex + 1u], positions[3u * vertex + 2u]);
}

fn to_clip(world: vec3f) -> vec4f {
    return frame.view_proj * vec4f(world, 1.0);
}
