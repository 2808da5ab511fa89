// The fragment stage of every lit mode: the mode's shade() of the pixel.
@fragment
fn fs_main(vertex: {{VARYINGS}}, @builtin(front_facing) is_front: bool) -> @location(0) vec4f {
    return shade(vertex, is_front);
}
