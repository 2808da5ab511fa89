// The physical model of the notes' first slides, beside the empirical one: Fresnel's equation
// and Cook and Torrance's microfacets. illumination.wgsl's light_term() calls physical_term()
// where PHYSICAL is set; the directional-albedo pass (albedo.wgsl) integrates it. Its twin,
// the reference the tests trust, is wgshade/model/illumination.py's physical_term().

override FRESNEL_SCHLICK: bool = false;
const PI: f32 = 3.14159265358979;

// Branch-free: a zero vector stays zero (0 * 1e15), never NaN.
fn safe_normalise(v: vec3f) -> vec3f {
    return v * inverseSqrt(max(dot(v, v), 1e-30));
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
// term weighted by what Fresnel transmits on the way in (N.L) and out (N.V), none for a
// conductor: so no setting reflects more than it receives (albedo.wgsl integrates it). In the
// empirical model's units (a white Lambert surface facing the light returns Ip): pi f (N.L).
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
    let transmitted = (1.0 - fresnel(n_dot_l, n, k)) * (1.0 - fresnel(n_dot_v, n, k))
        * (1.0 - material.extinction.w);
    let term = diffuse * transmitted * n_dot_l + specular;
    return select(vec3f(0.0), term, n_dot_l > 0.0 && n_dot_v > 0.0);
}
