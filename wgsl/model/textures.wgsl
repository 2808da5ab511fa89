//! import lighting_bindings, noise, mappings
// Rayshade's solid textures (libtext's checker.c, marble.c, wood.c, fbm.c, bump.c,
// fbmbump.c, stripe.c), applied in order at a shading point, as its TextApply applies them: each at the
// point in its own texture space. Its twin, the reference the tests trust, is
// wgshade/model/textures.py; the records are laid out by wgshade/gpu/solid_textures.py.
// TEXTURE_KINDS (bit k: kind k is in the scene) folds away the kinds a scene has not.
override TEXTURE_KINDS: u32 = 0u;

struct Textured {
    normal: vec3f,   // the shading normal
    colour: vec3f,   // what scales the surface's ambient and diffuse colours
}

// The buffer's float at `at`: from the uniform that holds its head where it lies there
// (llvmpipe gathers a uniform's words at once; a storage buffer it reads a lane at a time).
fn texture_value(at: u32) -> f32 {
    if (at < TEXTURE_HEAD_FLOATS) {
        return texture_head[at / 4u][at % 4u];
    }
    return solid_textures[at];
}

// The four floats from `at`, a multiple of 4 (every record, surface and colour map is).
fn texture_vector(at: u32) -> vec4f {
    if (at < TEXTURE_HEAD_FLOATS) {
        return texture_head[at / 4u];
    }
    return vec4f(solid_textures[at], solid_textures[at + 1u], solid_textures[at + 2u],
                 solid_textures[at + 3u]);
}

fn has_texture(kind: u32) -> bool {
    return (TEXTURE_KINDS & (1u << kind)) != 0u;
}

// The point in the texture space of the record at `at`.
fn texture_point(at: u32, point: vec3f) -> vec3f {
    let p = vec4f(point, 1.0);
    return vec3f(dot(texture_vector(at + 4u), p), dot(texture_vector(at + 8u), p),
                 dot(texture_vector(at + 12u), p));
}

fn texture_surface(at: u32) -> Material {
    return Material(texture_vector(at), texture_vector(at + 4u), texture_vector(at + 8u),
                    texture_vector(at + 12u), texture_vector(at + 16u),
                    texture_vector(at + 20u), texture_vector(at + 24u),
                    texture_vector(at + 28u), texture_vector(at + 32u));
}

// checker.c: odd cells (the whole parts of x, y, z, each 1 - p where p <= 0, summed) take the
// checker's surface.
fn checker_odd(p: vec3f) -> bool {
    let whole = vec3u(floor(select(1.0 - p, p, p > vec3f(0.0))));
    return ((whole.x + whole.y + whole.z) & 1u) == 1u;
}

fn marble_value(p: vec3f) -> f32 {
    return pow(0.5 * (sin(8.0 * chaos(p, 6u) + 7.0 * p.z) + 1.0), 0.77);
}

fn wood_colour(p: vec3f) -> vec3f {
    let noise = chaos(p, 7u);
    let layer = abs(sin(sin(8.0 * noise + 7.0 * p.x + 3.0 * p.y)));
    let perturb = abs(sin(40.0 * noise + 50.0 * p.z));
    let ring = pow(0.5 * (layer + 1.0), 0.6);
    let brown = ring * (0.6 * perturb + 0.3);
    let green_layer = ring * (0.2 * perturb + 0.8);
    let green = 0.5 * pow(layer, 0.3);
    return vec3f((0.5 * brown + 0.35 * green_layer) * 2.0 * green,
                 green * max(brown, green_layer) * (0.15 * perturb + 0.85),
                 (0.25 * brown + 0.35 * green_layer) * 2.0 * green);
}

// fbm.c's value: offset below thresh, else offset + scale (fBm - thresh).
fn fbm_value(at: u32, p: vec3f) -> f32 {
    let values = texture_vector(at + 16u);   // offset, scale, omega, lambda
    let more = texture_vector(at + 20u);     // octaves, thresh
    let value = fbm(p, values.z, values.w, u32(more.x));
    return select(values.x + values.y * (value - more.y), values.x, value < more.y);
}

// The colour a value scales by: its colour map's entry int(255 value), clamped, or the value.
fn mapped(at: u32, value: f32) -> vec3f {
    let map = texture_value(at + 3u);
    if (map < 0.0) {
        return vec3f(value);
    }
    let index = u32(clamp(trunc(255.0 * value), 0.0, 255.0));
    return texture_vector(u32(map) + 4u * index).rgb;
}

// stripe.c at (u, v): (on its surface: 1 or 0, fu, fv), as wgshade/model/textures.py's
// stripe_bump.
fn stripe_bump(width: f32, bump: f32, uv_raw: vec2f) -> vec3f {
    let uv = uv_raw - floor(uv_raw);
    if (all(uv > vec2f(2.0 * width)) && all(uv <= vec2f(1.0 - width))) {
        return vec3f(0.0);
    }
    if (any(uv < vec2f(width))) {
        return vec3f(1.0, 0.0, 0.0);
    }
    let p = (uv - width) / (1.0 - width);
    if (p.y < p.x) {
        return select(vec3f(0.0, bump, 0.0), vec3f(0.0, 0.0, -bump), p.y < 1.0 - p.x);
    }
    return select(vec3f(0.0, 0.0, bump), vec3f(0.0, -bump, 0.0), p.y < 1.0 - p.x);
}

// vecmath.c's MakeBump.
fn make_bump(normal: vec3f, found: Mapped, fu: f32, fv: f32) -> vec3f {
    return unit_or_zero(normal + fu * cross(normal, found.dpdv) - fv * cross(normal, found.dpdu));
}

fn unit_or_zero(v: vec3f) -> vec3f {
    let length_squared = dot(v, v);
    return select(vec3f(0.0), v * inverseSqrt(length_squared), length_squared > 0.0);
}

// The current material's textures at `point` (the device's coordinates) with shading normal
// `normal`: a checker's odd cells make its surface the current material.
fn solid_textured(point: vec3f, normal: vec3f) -> Textured {
    var result = Textured(normal, vec3f(1.0));
    if (TEXTURE_KINDS == 0u) {
        return result;
    }
    var at = u32(material.transmitted.w);
    if (at == 0u) {
        return result;
    }
    loop {
        let kind = u32(texture_value(at));
        let p = texture_point(at, point);
        if (has_texture(TEXTURE_CHECKER) && kind == TEXTURE_CHECKER) {
            if (checker_odd(p)) {
                material = texture_surface(u32(texture_value(at + 2u)));
                result.colour = vec3f(1.0);
            }
        } else if (has_texture(TEXTURE_MARBLE) && kind == TEXTURE_MARBLE) {
            result.colour *= mapped(at, marble_value(p));
        } else if (has_texture(TEXTURE_WOOD) && kind == TEXTURE_WOOD) {
            result.colour *= wood_colour(p);
        } else if (has_texture(TEXTURE_FBM) && kind == TEXTURE_FBM) {
            result.colour *= mapped(at, fbm_value(at, p));
        } else if (has_texture(TEXTURE_BUMP) && kind == TEXTURE_BUMP) {
            result.normal = unit_or_zero(result.normal + texture_value(at + 16u) * dnoise3(p));
        } else if (has_texture(TEXTURE_STRIPE) && kind == TEXTURE_STRIPE) {
            let values = texture_vector(at + 16u);   // width, bump, where its mapping is
            let found = texture_uv(u32(values.z), point, normal);
            let stripe = stripe_bump(values.x, values.y, found.uv);
            if (stripe.x != 0.0) {
                material = texture_surface(u32(texture_value(at + 2u)));
                result.colour = vec3f(1.0);
            } else {
                result.normal = make_bump(result.normal, found, stripe.y, stripe.z);
            }
        } else if (has_texture(TEXTURE_FBMBUMP) && kind == TEXTURE_FBMBUMP) {
            let values = texture_vector(at + 16u);   // offset, scale, omega, lambda
            let octaves = u32(texture_value(at + 20u));
            result.normal = unit_or_zero(result.normal + values.x
                                         + values.y * vfbm(p, values.z, values.w, octaves));
        }
        if (texture_value(at + 1u) != 0.0) {
            break;
        }
        at += TEXTURE_RECORD;
    }
    return result;
}
