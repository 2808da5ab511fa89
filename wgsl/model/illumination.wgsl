//! import lighting_bindings, physical, rays, atmosphere
// The notes' illumination model, evaluated by every shading mode. Its twin, the
// reference the tests trust, is wgshade/model/illumination.py:
//   I = Ia*Ka*Ca + sum_i fatt_i * Ip_i * [Kd*Cd*max(N.L, 0) + Ks*Cs*spec_i]

// The model's choices are pipeline constants, so that each variant compiles to straight code.
override SPECULAR_MODEL: u32 = 0u;   // 0: Phong (R.V)^n, 1: Blinn (N.H)^n
override POWER_MODEL: u32 = 0u;      // 0: exact cos^n, 1: cos / (n - n*cos + cos), 2: table
override VIEWER_INFINITE: bool = false;
override CLAMP_LIGHTS: bool = false;  // normalise=clamp: each light at frame.light_limit (1/m)
override PHYSICAL: bool = false;      // the microfacet model (physical.wgsl) instead
// The vertex colour is a radiosity solution (wgshade/radiosity/solver.py): the point's ambient and
// diffuse light, scaled by the material's ambient colour, to which the lights add their
// specular terms (the material's diffuse colour is 0 there).
override RADIOSITY: bool = false;
// Some surface of the scene lets the light of lights behind it through (Rayshade's translu).
override TRANSLUCENT: bool = false;
// Blinn with the viewer at infinity: a light at infinity's H is the same at every point, and
// is computed once a frame (Light.halfway), the notes' cheaper Phong shading. Off where V is
// not the viewer's (the trace mode's reflected rays).
override CONSTANT_HALFWAY: bool = false;
const SPECULAR_PHONG: u32 = 0u;
const POWER_EXACT: u32 = 0u;
const POWER_TABLE: u32 = 2u;
const POWER_TABLE_SIZE: u32 = {{POWER_TABLE_SIZE}}u;

// cos^n linearly interpolated in the drawn object's row of the look-up table (power_table,
// cos^n at cos = i / (POWER_TABLE_SIZE - 1)), which the material's ambient.w indexes.
fn table_power(c: f32) -> f32 {
    let x = c * f32(POWER_TABLE_SIZE - 1u);
    let below = min(u32(x), POWER_TABLE_SIZE - 2u);
    let row = u32(material.ambient.w) * POWER_TABLE_SIZE + below;
    return mix(power_table[row], power_table[row + 1u], x - f32(below));
}

// Zero where cos <= 0. The value is computed for a positive stand-in and then selected, so
// that neither pow(0, 0) nor 0/0 is ever evaluated into the result.
fn cos_power(cosine: f32, n: f32) -> f32 {
    let c = select(1.0, cosine, cosine > 0.0);
    var value: f32;
    if (POWER_MODEL == POWER_EXACT) {
        value = pow(c, n);
    } else if (POWER_MODEL == POWER_TABLE) {
        value = table_power(c);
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
    return safe_normalise(frame.eye.xyz + frame.lens.xyz - point);   // (lens: trace.wgsl)
}

// Light kinds, stored in Light.position.w (generated from wgshade/gpu/layout.py's LIGHT_KINDS):
// at infinity (constant L, fatt = 1), point with fatt = 1, point with attenuation, spot.
{{LIGHT_KINDS}}

// Rayshade's spot (spot.c): cos^power of the angle between the spot's axis and the way its
// light travels to the point, 0 behind it, times a smooth step (3 - 2t) t^2 from 0 at the
// outer cone's cosine to 1 at the inner's (a spot with no cone has cos -2 and -1: always 1).
const SPOT_CAP: f32 = 1e30;

fn spot_factor(light: Light, to_light: vec3f) -> f32 {
    let cosine = -dot(to_light, light.spot.xyz);
    let c = select(1.0, cosine, cosine > 0.0);
    let t = saturate((cosine - light.cone.x) / max(light.cone.y - light.cone.x, 1e-30));
    // (a negative power grows without bound towards 90 degrees: kept finite, as 0 x inf is NaN)
    let share = min(pow(c, light.spot.w), SPOT_CAP);
    return select(0.0, share * (3.0 - 2.0 * t) * t * t, cosine > 0.0);
}

// Rayshade's translucency (shade.c's LightRay, the notes' incoherent transmission): a light
// behind the surface comes through it, K * translucent * (-N.L) diffusely and as the
// highlight K * body * (-R.V)^stexp, `through` being -R.V (none where stexp is below 1e-5).
fn transmitted_term(n_dot_l: f32, through: f32) -> vec3f {
    let c = select(1.0, through, through > 0.0);
    let highlight = select(0.0, pow(c, material.translucent.w),
                           through > 0.0 && material.translucent.w >= 1e-5);
    return material.translucent.rgb * -n_dot_l + material.transmitted.rgb * highlight;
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
    } else if (CONSTANT_HALFWAY && kind == LIGHT_DIRECTIONAL) {
        cosine = dot(normal, light.halfway.xyz);
    } else {
        cosine = dot(normal, safe_normalise(to_light + view));
    }
    var term: vec3f;
    if (PHYSICAL) {
        term = physical_term(n_dot_l, normal, to_light, view, diffuse);
    } else {
        // Branch-free on N.L: a light behind the surface adds nothing, diffuse or specular.
        let specular = select(0.0, cos_power(cosine, material.specular.w), n_dot_l > 0.0);
        term = diffuse * max(n_dot_l, 0.0) + material.specular.rgb * specular;
    }
    if (TRANSLUCENT && n_dot_l <= 0.0) {
        term = transmitted_term(n_dot_l, dot(to_light, view) - 2.0 * n_dot_l * dot(normal, view));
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
    var diffuse = material.diffuse.rgb * colour;
    var intensity = frame.ambient.rgb * material.ambient.rgb * colour;
    if (RADIOSITY) {
        diffuse = material.diffuse.rgb;
        intensity = material.ambient.rgb * colour;
    }
    intensity *= unlit_share();   // (0 in the trace mode's later groups of lights)
    {{LIGHT_SUM}}
    return intensity;
}

// The interpolated normal made unit, on the side that faces the viewer.
fn facing(normal: vec3f, is_front: bool) -> vec3f {
    let unit = safe_normalise(normal);
    return select(-unit, unit, is_front);
}
