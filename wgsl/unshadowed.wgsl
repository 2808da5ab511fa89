// The raster modes cast no shadow rays: every light is seen (folded away by the compiler).
fn light_visibility(point: vec3f, normal: vec3f, to_light: vec3f, distance: f32,
                    light: Light) -> f32 {
    return 1.0;
}
