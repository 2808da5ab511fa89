//! import lighting_bindings, noise, mappings, images
// Rayshade's solid textures (libtext's checker.c, marble.c, wood.c, fbm.c, bump.c,
// fbmbump.c, blotch.c, cloud.c, sky.c, windy.c, mount.c, gloss.c, stripe.c; imagetext.c's in
// images.wgsl), applied in order at a shading point, as its TextApply applies them: each at the
// point in its own texture space. Its twin, the reference the tests trust, is
// wgshade/model/textures.py; the records are laid out by wgshade/gpu/solid_textures.py.
// TEXTURE_KINDS (bit k: kind k is in the scene) folds away the kinds a scene has not.
override TEXTURE_KINDS: u32 = 0u;
// The scene's whole buffer lies in the head: the storage reads fold away (llvmpipe reads them
// even where no lane needs them).
override TEXTURES_IN_HEAD: bool = false;

// Where the ray that meets the shading point began (w 1), which cloud reads: hit_surface sets
// it; elsewhere (w 0) the ray is the eye's.
var<private> ray_start: vec4f;

struct Textured {
    normal: vec3f,   // the shading normal
    colour: vec3f,   // what scales the surface's ambient and diffuse colours
}

// The buffer's float at `at`: from the uniform that holds its head where it lies there
// (llvmpipe gathers a uniform's words at once; a storage buffer it reads a lane at a time).
fn texture_value(at: u32) -> f32 {
    if (TEXTURES_IN_HEAD || at < TEXTURE_HEAD_FLOATS) {
        return texture_head[at / 4u][at % 4u];
    }
    return solid_textures[at];
}

// The four floats from `at`, a multiple of 4 (every record, surface and colour map is).
fn texture_vector(at: u32) -> vec4f {
    if (TEXTURES_IN_HEAD || at < TEXTURE_HEAD_FLOATS) {
        return texture_head[at / 4u];
    }
    return vec4f(solid_textures[at], solid_textures[at + 1u], solid_textures[at + 2u],
                 solid_textures[at + 3u]);
}

fn has_texture(kind: u32) -> bool {
    return (TEXTURE_KINDS & (1u << kind)) != 0u;
}

// The point moved by the 3 x 4 matrix whose rows begin at `row`.
fn texture_moved(row: u32, point: vec3f) -> vec3f {
    let p = vec4f(point, 1.0);
    return vec3f(dot(texture_vector(row), p), dot(texture_vector(row + 4u), p),
                 dot(texture_vector(row + 8u), p));
}

// The point in the texture space of the record at `at`.
fn texture_point(at: u32, point: vec3f) -> vec3f {
    return texture_moved(at + 4u, point);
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

// blotch.c: the blotch surface's weight, (Noise3 - mix) / (1 - mix) above mix, else 0.
fn blotch_weight(at: u32, p: vec3f) -> f32 {
    let mix_at = texture_value(at + 16u);
    let value = noise3(p);
    return select(0.0, (value - mix_at) / (1.0 - mix_at), value > mix_at);
}

// surface.c's SurfaceBlend(material, other, 1 - weight, weight), kept below weight 1e-5: every
// value the weighted sum but the object's own numbers (its index, first face and records).
fn blend_surface(other: Material, weight: f32) {
    if (weight < 1e-5) {
        return;
    }
    let m = material;
    material.ambient = vec4f(mix(m.ambient.rgb, other.ambient.rgb, weight), m.ambient.w);
    material.diffuse = vec4f(mix(m.diffuse.rgb, other.diffuse.rgb, weight), m.diffuse.w);
    material.specular = mix(m.specular, other.specular, weight);
    let shadowed = select(max(m.surface.x, other.surface.x), other.surface.x,
                          1.0 - weight < 1e-5);
    material.surface = vec4f(shadowed, mix(m.surface.yzw, other.surface.yzw, weight));
    material.body = mix(m.body, other.body, weight);
    material.physical = mix(m.physical, other.physical, weight);
    material.extinction = mix(m.extinction, other.extinction, weight);
    material.translucent = mix(m.translucent, other.translucent, weight);
    material.transmitted = vec4f(mix(m.transmitted.rgb, other.transmitted.rgb, weight),
                                 m.transmitted.w);
}

// fBm (omega, lambda, octaves from the record's values at `values`) mapped from
// [-maxval, maxval] to [0, 1].
fn fbm_unit(p: vec3f, values: vec4f, maxval: f32) -> f32 {
    return (maxval + fbm(p, values.y, values.z, u32(values.w))) * 0.5 / maxval;
}

// sky.c's It: fBm in [0, 1] from lthresh (0) to cthresh (1), clamped, to the power scale.
fn sky_value(at: u32, p: vec3f) -> f32 {
    let values = texture_vector(at + 16u);   // scale, omega, lambda, octaves
    let thresholds = texture_vector(at + 20u);   // cthresh, lthresh
    let unit_value = fbm_unit(p, values, 1.0 / (1.0 - values.y));
    let value = clamp((unit_value - thresholds.y) / (thresholds.x - thresholds.y), 0.0, 1.0);
    return select(value, pow(value, values.x), values.x != 0.0);
}

// cloud.c: (transparency, It) where the ray from `origin` meets `point` (both in the
// device's space), the ray taken by the record's second matrix (Rayshade's TextRayToPrim).
fn cloud_value(at: u32, p: vec3f, origin: vec3f, point: vec3f) -> vec2f {
    let values = texture_vector(at + 16u);   // scale, omega, lambda, octaves
    let more = texture_vector(at + 20u);     // cthresh, lthresh, transcale, maxval
    let start = texture_moved(at + 24u, origin);
    let direction = normalize(texture_moved(at + 24u, point) - start);
    let squared = dot(start, start);
    if (squared < 1.0 + 1e-5) {
        return vec2f(1.0, 0.0);
    }
    let value = clamp(fbm_unit(p, values, more.w), 0.0, 1.0);
    let distance = sqrt(squared);
    let limb_cos = sqrt(squared - 1.0) / distance;
    let limb = (-dot(start, direction) / distance - limb_cos) / (1.0 - limb_cos);
    let transp = 1.0 - (value - more.x - (more.y - more.x) * (1.0 - limb)) / more.z;
    return vec2f(clamp(transp, 0.0, 1.0), value);
}

// The origin of the ray that meets `point`: ray_start, or the eye's (from its plane for an
// orthographic camera).
fn texture_ray_origin(point: vec3f) -> vec3f {
    if (ray_start.w > 0.0) {
        return ray_start.xyz;
    }
    if (frame.orthographic > 0.0) {
        let view = frame.view_direction.xyz;
        return point - view * dot(point - frame.eye.xyz, view);
    }
    return frame.eye.xyz;
}

// textaux.c's Windy: octaves of DNoise3 weighed by a wind field, added to bscale DNoise3.
fn windy_bump(at: u32, p: vec3f) -> vec3f {
    let values = texture_vector(at + 16u);   // scale, wscale, cscale, bscale
    let more = texture_vector(at + 20u);     // octaves, tscale, hscale, offset
    let field = select(1.0, values.z * chaos(p * values.y, 7u), values.z != 0.0);
    var bump = values.w * dnoise3(p);
    var weight = field;
    var scale = 1.0;
    for (var octave = 0u; octave < u32(more.x); octave++) {
        scale *= more.y;
        bump += weight * dnoise3(p * scale);
        weight *= more.z;
    }
    return bump * (field + more.w);
}

// mount.c: the colour map's entry int(256 (z + turb Chaos(p, 7) - slope (1 - n_z))), clamped.
fn mount_colour(at: u32, p: vec3f, normal: vec3f) -> vec3f {
    let values = texture_vector(at + 16u);   // turb, slope
    let height = p.z + values.x * chaos(p, 7u) - values.y * (1.0 - normal.z);
    let index = u32(clamp(trunc(height * 256.0), 0.0, 255.0));
    return texture_vector(u32(texture_value(at + 3u)) + 4u * index).rgb;
}

// gloss.c: the normal moved by (1 - glossiness) times the sample's point of the unit square
// along VecCoordSys's axes (u = (-n_y, n_x, 0), or (n_z, 0, -n_x) where that is 0; v = n x u).
fn glossed(at: u32, normal: vec3f) -> vec3f {
    var u = vec3f(-normal.y, normal.x, 0.0);
    if (dot(u, u) == 0.0) {
        u = vec3f(normal.z, 0.0, -normal.x);
    }
    u = unit_or_zero(u);
    let v = unit_or_zero(cross(normal, u));
    let point = frame.sample_point.xy * (1.0 - texture_value(at + 16u));
    return unit_or_zero(normal + point.x * u + point.y * v);
}

// The current material's textures at `point` (the device's coordinates) with shading normal
// `normal`: a checker's odd cells make its surface the current material, blotch blends its
// surface into it, mount, sky and cloud change its colours (and sky and cloud its
// transparency), image the value its component names (or the normal); the others scale the colour returned, which blotch first folds into it.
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
        } else if (has_texture(TEXTURE_BLOTCH) && kind == TEXTURE_BLOTCH) {
            material.ambient *= vec4f(result.colour, 1.0);
            material.diffuse *= vec4f(result.colour, 1.0);
            result.colour = vec3f(1.0);
            blend_surface(texture_surface(u32(texture_value(at + 2u))), blotch_weight(at, p));
        } else if (has_texture(TEXTURE_CLOUD) && kind == TEXTURE_CLOUD) {
            let cloud = cloud_value(at, p, texture_ray_origin(point), point);
            let scale = texture_value(at + 16u);
            material.surface.z = cloud.x;
            material.ambient *= vec4f(vec3f(1.0 - cloud.x), 1.0);
            material.diffuse *= vec4f(vec3f((1.0 - cloud.x) * (1.0 - scale + scale * cloud.y)),
                                      1.0);
        } else if (has_texture(TEXTURE_SKY) && kind == TEXTURE_SKY) {
            let value = sky_value(at, p);
            material.surface.z = 1.0 - value;
            material.ambient *= vec4f(vec3f(value), 1.0);
            material.diffuse *= vec4f(vec3f(value), 1.0);
        } else if (has_texture(TEXTURE_WINDY) && kind == TEXTURE_WINDY) {
            result.normal = unit_or_zero(result.normal
                                         + texture_value(at + 16u) * windy_bump(at, p));
        } else if (has_texture(TEXTURE_MOUNT) && kind == TEXTURE_MOUNT) {
            let colour = vec4f(mount_colour(at, p, result.normal), 1.0);
            material.ambient *= colour;
            material.diffuse *= colour;
            material.specular *= colour;
        } else if (has_texture(TEXTURE_GLOSS) && kind == TEXTURE_GLOSS) {
            result.normal = glossed(at, result.normal);
        } else if (has_texture(TEXTURE_IMAGE) && kind == TEXTURE_IMAGE) {
            // (the colour so far folded in first: the image may put its surface in place)
            material.ambient *= vec4f(result.colour, 1.0);
            material.diffuse *= vec4f(result.colour, 1.0);
            result.colour = vec3f(1.0);
            result.normal = image_textured(at, point, normal, result.normal);
        }
        if (texture_value(at + 1u) != 0.0) {
            break;
        }
        at += TEXTURE_RECORD;
    }
    return result;
}
