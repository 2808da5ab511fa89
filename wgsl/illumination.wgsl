// The notes' illumination model, evaluated by every shading mode. Its twin, the
// reference the tests trust, is wgshade/illumination.py:
//   I = Ia*Ka*Ca + sum_i fatt_i * Ip_i * [Kd*Cd*max(N.L, 0) + Ks*Cs*spec_i]

// The model's choices are pipeline constants, so that each variant compiles to straight code.
override SPECULAR_MODEL: u32 = 0u;   // 0: Phong (R.V)^n, 1: Blinn (N.H)^n
override POWER_MODEL: u32 = 0u;      // 0: exact cos^n, 1: cos / (n - n*cos + cos)
override VIEWER_INFINITE: bool = false;
override CLAMP_LIGHTS: bool = false;  // normalise=clamp: each light at frame.light_limit (1/m)
override PHYSICAL: bool = false;      // the microfacet model instead of the empirical one
override FRESNEL_SCHLICK: bool = false;
const PI: f32 = 3.14159265358979;
const SPECULAR_PHONG: u32 = 0u;
const POWER_EXACT: u32 = 0u;

// Branch-free: a zero vector stays zero (0 * 1e15), never NaN.
fn safe_normalise(v: vec3f) -> vec3f {
    return v * inverseSqrt(max(dot(v, v), 1e-30));
}

// Zero where cos <= 0. The value is computed for a positive stand-in and then selected, so
// that neither pow(0, 0) nor 0/0 is ever evaluated into the result.
fn cos_power(cosine: f32, n: f32) -> f32 {
    let c = select(1.0, cosine, cosine > 0.0);
    var value: f32;
    if (POWER_MODEL == POWER_EXACT) {
        value = pow(c, n);
    } else {
        value = c / (n - n * c + c);
    }
    return select(0.0, value, cosine > 0.0);
}

// fatt = min(1 / (c1 + c2 d + c3 d^2), 1); a denominator <= 1 leaves the light unattenuated.
fn attenuation(distance: f32, c: vec3f) -> f32 {
    let denominator = c.x + c.y * distance + c.z * distance * distance;
    return select(1.0, 1.0 / denominator, denominator > 1.0);
}

fn view_vector(point: vec3f) -> vec3f {
    if (VIEWER_INFINITE) {
        return frame.view_direction.xyz;
    }
    return safe_normalise(frame.eye.xyz - point);
}

// Light kinds, stored in Light.position.w (generated from wgshade/layout.py's LIGHT_KINDS):
// at infinity (constant L, fatt = 1), point with fatt = 1, point with attenuation, spot.
{{LIGHT_KINDS}}

// Rayshade's spot (spot.c): cos^power of the angle between the spot's axis and the way its
// light travels to the point, 0 behind it, times a smooth step (3 - 2t) t^2 from 0 at the
// outer cone's cosine to 1 at the inner's (a spot with no cone has cos -2 and -1: always 1).
fn spot_factor(light: Light, to_light: vec3f) -> f32 {
    let cosine = -dot(to_light, light.spot.xyz);
    let c = select(1.0, cosine, cosine > 0.0);
    let t = saturate((cosine - light.cone.x) / max(light.cone.y - light.cone.x, 1e-30));
    return select(0.0, pow(c, light.spot.w) * (3.0 - 2.0 * t) * t * t, cosine > 0.0);
}

// The share of light reflected at incidence cosine `c` by a surface of complex index n + ik
// per channel, from air: the exact Fresnel equation for unpolarised light (with k = 0 the
// dielectric's), or Schlick's F0 + (1 - F0)(1 - c)^5.
fn fresnel(c: f32, n: vec3f, k: vec3f) -> vec3f {
    let cosine = clamp(c, 0.0, 1.0);
    if (FRESNEL_SCHLICK) {
        let f0 = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
        return f0 + (1.0 - f0) * pow(1.0 - cosine, 5.0);
    }
    let cos2 = cosine * cosine;
    let sin2 = 1.0 - cos2;
    let t0 = n * n - k * k - sin2;
    let a2b2 = sqrt(t0 * t0 + 4.0 * n * n * k * k);
    let a = sqrt(max(0.5 * (a2b2 + t0), vec3f(0.0)));
    let t1 = a2b2 + cos2;
    let t2 = 2.0 * cosine * a;
    let rs = (t1 - t2) / max(t1 + t2, vec3f(1e-30));
    let t3 = cos2 * a2b2 + sin2 * sin2;
    let t4 = t2 * sin2;
    let rp = rs * (t3 - t4) / max(t3 + t4, vec3f(1e-30));
    return 0.5 * (rp + rs);
}

// Cook and Torrance's surface, as Foley and van Dam give it: Beckmann's facet distribution D
// of rms slope m, the geometric attenuation G = min(1, 2(N.H)(N.V)/(V.H), 2(N.H)(N.L)/(V.H))
// and Fresnel's F at the facets' angle, f = F D G / (4 (N.L)(N.V)); plus Lambert's diffuse
// term weighted by what Fresnel transmits at N.L, none for a conductor. In the empirical
// model's units (a white Lambert surface facing the light returns Ip): pi f (N.L).
fn physical_term(n_dot_l: f32, normal: vec3f, to_light: vec3f, view: vec3f,
                 diffuse: vec3f) -> vec3f {
    let halfway = safe_normalise(to_light + view);
    let n_dot_v = dot(normal, view);
    let n_dot_h = max(dot(normal, halfway), 1e-6);
    let v_dot_h = max(dot(view, halfway), 1e-6);
    let m2 = material.physical.w * material.physical.w;
    let cos2 = n_dot_h * n_dot_h;
    let d = exp((cos2 - 1.0) / (cos2 * m2)) / (PI * m2 * cos2 * cos2);
    let g = min(1.0, 2.0 * n_dot_h * min(n_dot_v, n_dot_l) / v_dot_h);
    let n = material.physical.xyz;
    let k = material.extinction.xyz;
    let specular = fresnel(v_dot_h, n, k) * (PI * d * g / (4.0 * max(n_dot_v, 1e-6)));
    let transmitted = (1.0 - fresnel(n_dot_l, n, k)) * (1.0 - material.extinction.w);
    let term = diffuse * transmitted * n_dot_l + specular;
    return select(vec3f(0.0), term, n_dot_l > 0.0 && n_dot_v > 0.0);
}

// One light's term: fatt * Ip * [Kd*Cd*max(N.L, 0) + Ks*Cs*spec], clamped at 1/m for `clamp`;
// `diffuse` is Kd*Cd at the point. For a handful of lights `kind` is a constant of the
// pipeline and its branches fold away.
fn light_term(light: Light, kind: u32, point: vec3f, normal: vec3f, view: vec3f,
              diffuse: vec3f) -> vec3f {
    var to_light = light.position.xyz;
    var fatt = 1.0;
    var distance = 1e20;   // to a light at infinity
    if (kind != LIGHT_DIRECTIONAL) {
        let offset = light.position.xyz - point;
        to_light = safe_normalise(offset);
        distance = length(offset);
        if (kind == LIGHT_POINT_ATTENUATED || kind == LIGHT_SPOT) {
            fatt = attenuation(distance, light.attenuation.xyz);
        }
        if (kind == LIGHT_SPOT) {
            fatt *= spot_factor(light, to_light);
        }
    }
    let n_dot_l = dot(normal, to_light);
    var cosine: f32;
    if (SPECULAR_MODEL == SPECULAR_PHONG) {
        cosine = dot(2.0 * n_dot_l * normal - to_light, view);
    } else {
        cosine = dot(normal, safe_normalise(to_light + view));
    }
    // Branch-free on N.L: a light behind the surface adds nothing, diffuse or specular.
    let specular = select(0.0, cos_power(cosine, material.specular.w), n_dot_l > 0.0);
    var term = diffuse * max(n_dot_l, 0.0) + material.specular.rgb * specular;
    if (PHYSICAL) {
        term = physical_term(n_dot_l, normal, to_light, view, diffuse);
    }
    // 1 but where the trace mode finds the light hidden or seen through transparent
    // surfaces (untraced.wgsl, trace.wgsl)
    let visible = light_visibility(point, normal, to_light, distance, light);
    let contribution = fatt * visible * light.colour.rgb * term;
    if (CLAMP_LIGHTS) {
        return min(contribution, vec3f(frame.light_limit));
    }
    return contribution;
}

// Linear, unclamped intensity at `point` with unit normal `normal`: ambient plus every light.
// `colour` is the surface's own colour there (a mesh's vertex colours; 1 without them), which
// scales the material's ambient and diffuse colours.
fn illuminate(point: vec3f, normal: vec3f, colour: vec3f) -> vec3f {
    return illuminate_from(point, normal, colour, view_vector(point));
}

// The same, seen along `view` (unit, towards the viewer): the trace mode's reflected rays.
fn illuminate_from(point: vec3f, normal: vec3f, colour: vec3f, view: vec3f) -> vec3f {
    let diffuse = material.diffuse.rgb * colour;
    var intensity = frame.ambient.rgb * material.ambient.rgb * colour;
    {{LIGHT_SUM}}
    return intensity;
}
