// The fragment stage of every lit mode: the mode's shade() of the pixel.
@fragment
// (vec4u for deferred Phong's surface texel)
fn fs_main(vertex: {{VARYINGS}}, @builtin(front_facing) is_front: bool
           ) -> @location(0) {{SHADED}} {
    material = drawn_material;
    return shade(vertex, is_front);
}
