// The notes' illumination model, evaluated by every shading mode. Its twin, the
// reference the tests trust, is wgshade/illumination.py:
//   I = Ia*Ka*Ca + sum_i fatt_i * Ip_i * [Kd*Cd*max(N.L, 0) + Ks*Cs*spec_i]

const SPECULAR_PHONG: u32 = 0u;  // (R.V)^n
const POWER_EXACT: u32 = 0u;     // cos^n; otherwise cos / (n - n*cos + cos)

fn safe_normalise(v: vec3f) -> vec3f {
    let length_squared = dot(v, v);
    if (length_squared > 1e-30) {
        return v * inverseSqrt(length_squared);
    }
    return vec3f(0.0);
}

fn cos_power(cosine: f32, n: f32) -> f32 {
    if (cosine <= 0.0) {
        return 0.0;
    }
    if (frame.power_model == POWER_EXACT) {
        return pow(cosine, n);
    }
    return cosine / (n - n * cosine + cosine);
}

// fatt = min(1 / (c1 + c2 d + c3 d^2), 1); a denominator <= 1 leaves the light unattenuated.
fn attenuation(distance: f32, c: vec3f) -> f32 {
    let denominator = c.x + c.y * distance + c.z * distance * distance;
    return select(1.0, 1.0 / denominator, denominator > 1.0);
}

fn view_vector(point: vec3f) -> vec3f {
    if (frame.viewer_infinite != 0u) {
        return frame.view_direction.xyz;
    }
    return safe_normalise(frame.eye.xyz - point);
}

// Linear, unclamped intensity at `point` with unit normal `normal`.
fn illuminate(point: vec3f, normal: vec3f, material: Material) -> vec3f {
    let view = view_vector(point);
    var intensity = frame.ambient.rgb * material.ambient.rgb;
    for (var i = 0u; i < frame.light_count; i++) {
        let light = lights[i];
        var to_light = light.position.xyz;
        var fatt = 1.0;
        if (light.position.w != 0.0) {
            let offset = light.position.xyz - point;
            to_light = safe_normalise(offset);
            fatt = attenuation(length(offset), light.attenuation.xyz);
        }
        let n_dot_l = dot(normal, to_light);
        if (n_dot_l <= 0.0) {
            continue;
        }
        var cosine: f32;
        if (frame.specular_model == SPECULAR_PHONG) {
            cosine = dot(2.0 * n_dot_l * normal - to_light, view);
        } else {
            cosine = dot(normal, safe_normalise(to_light + view));
        }
        let term = material.diffuse.rgb * n_dot_l
            + material.specular.rgb * cos_power(cosine, material.specular.w);
        intensity += min(fatt * light.colour.rgb * term, vec3f(frame.light_limit));
    }
    return intensity;
}
