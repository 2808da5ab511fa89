//! import lighting_bindings, deferred_lighting, covered_runs, bvh, solids, shapes, textures
//! provides rays
// The trace mode's rays (through bvh.wgsl's hierarchies, solids.wgsl's scene): the scene's
// corners and vertex normals.
@group({{trace}}) @binding({{trace.normals}}) var<storage, read> trace_normals: array<f32>;
@group({{trace}}) @binding({{trace.indices}}) var<storage, read> trace_indices: array<u32>;
// Each vertex's colour: with radiosity, what the solution adds to the lights' direct light.
@group({{trace}}) @binding({{trace.colours}}) var<storage, read> trace_colours: array<f32>;
// Each vertex's (u, 1 - v) (gpu/geometry.py's texture_coordinates), which map uv blends.
@group({{trace}}) @binding({{trace.uvs}}) var<storage, read> trace_uvs: array<f32>;

// llvmpipe (Mesa 22.3) leaves every loop of an invocation, without a word, once its loops
// have run 65,535 steps in all (LP_MAX_TGSI_LOOP_ITERATIONS, counted per SIMD vector): a
// pixel whose many lights send shadow rays from every hit of a deep ray tree can run past it
// and lose shadows and reflections. Each pixel tells whether it did (note_loop_limit), and
// the renderer then lights the picture a group of lights a pass, light_group's, the passes'
// sums gathered in light_sums (summed).
struct LightGroup {
    first: u32,   // the lights this pass lights: first to before end
    end: u32,
    step: u32,    // ALL_LIGHTS, or the FIRST_GROUP, a MIDDLE_GROUP or the LAST_GROUP
    two: u32,     // 2, which the compiler cannot know: note_loop_limit's loop's steps
}
const ALL_LIGHTS: u32 = 0u;
const FIRST_GROUP: u32 = 1u;
const MIDDLE_GROUP: u32 = 2u;
const LAST_GROUP: u32 = 3u;
@group({{light_group}}) @binding({{light_group.group}}) var<uniform> light_group: LightGroup;
@group({{light_group}}) @binding({{light_group.loop_limit_hits}}) var<storage, read_write> loop_limit_hits: atomic<u32>;
@group({{light_group}}) @binding({{light_group.sums}}) var<storage, read_write> light_sums: array<vec4f>;
override LIGHTS_IN_GROUPS: bool = false;

// Once the limit is spent every loop runs a single step: a loop of two steps that runs one
// tells that this pixel's loops were cut short.
fn note_loop_limit() {
    var steps = 0u;
    for (var step = 0u; step < light_group.two; step++) {
        steps += 1u;
    }
    if (steps < 2u) {
        atomicAdd(&loop_limit_hits, 1u);
    }
}

// 1 where this pass adds what no light gives (the ambient term, or radiosity's solution, and
// the background that rays see), 0 in a later group of lights.
fn unlit_share() -> f32 {
    return select(1.0, 0.0, LIGHTS_IN_GROUPS && light_group.step > FIRST_GROUP);
}

// Whether this pass's sums are the pixels' whole colours (the last group's, or every light's).
fn summed_in_full() -> bool {
    return !LIGHTS_IN_GROUPS || light_group.step == LAST_GROUP;
}

// A pixel's colour from this pass's lights, added to what the earlier groups left (a pass
// with every light: its colour as it is).
fn summed(pixel: vec2u, colour: vec4f) -> vec4f {
    if (!LIGHTS_IN_GROUPS) {
        return colour;
    }
    let index = pixel.y * output.width + pixel.x;
    var total = colour.rgb;
    if (light_group.step != FIRST_GROUP) {
        total += light_sums[index].rgb;
    }
    if (light_group.step != LAST_GROUP) {
        light_sums[index] = vec4f(total, 0.0);
    }
    return vec4f(total, colour.a);
}
// Whether some surface of the scene lets light through (else a shadow ray stops at any hit).
override TRANSPARENT: bool = false;

// Whether each pixel's first ray is cast from the eye (a scene with exact shapes, whose rims
// no tessellation draws, or a lens): every run of the tile is lit.
override EYE_RAYS: bool = false;

// The way the eye's ray to a point travels (from the sample's point of the lens).
fn eye_ray(point: vec3f) -> vec3f {
    return select(safe_normalise(point - frame.eye.xyz - frame.lens.xyz),
                  -frame.view_direction.xyz, frame.orthographic > 0.0);
}

fn vertex_normal(vertex: u32) -> vec3f {
    return vec3f(trace_normals[3u * vertex], trace_normals[3u * vertex + 1u],
                 trace_normals[3u * vertex + 2u]);
}

struct PendingRay {
    origin: vec3f,
    direction: vec3f,
    weight: vec3f,    // what the colour it sees adds to the pixel, per channel
    share: vec3f,     // Rayshade's contribution, for the cutoff (weight before extinction)
    depth: u32,
    medium: vec2f,    // the index of refraction and extinct of what it travels through
    outside: vec4f,   // the media round that one, the nearer in xy (air where none)
    nesting: u32,     // how many solids it is in: 0 in air, where the atmosphere acts on it
}

// Room for Rayshade's ray tree walked depth first: each ray adds at most one pending ray.
const TREE_ROOM: u32 = 32u;
// Media nest as Rayshade's (shade.c, TransmitRay): entering a solid pushes its medium, leaving
// one pops back to the medium round it; three deep (a fourth forgets the outermost, taken to
// be air). The air's index is the atmosphere's (1 unless the scene gives one), its extinct 1.
fn air() -> vec2f {
    return vec2f(frame.atmosphere.y, 1.0);
}
const EPSILON: f32 = 1e-5;
const MAX_SHADOW_CROSSINGS: u32 = 1024u;

// How far off a surface a ray from `point` starts: a share of the point's own magnitude and of
// its distance from the eye (what bounds the rounding of a point rebuilt from depth, and of the
// scene's 32-bit coordinates), never of the scene's extent: an infinite plane beside a small
// object changes nothing for it. frame.ray_offset adds an orthographic camera's share of its
// depth span (its depth is linear over it).
fn offset_at(point: vec3f) -> f32 {
    let size = abs(point);
    return {{RAY_OFFSET_SHARE}} * (max(max(size.x, size.y), size.z) + distance(point, frame.eye.xyz))
        + frame.ray_offset;
}

// The rays a hit spawns, Rayshade's shade.c and TransmitRay(): the transmitted one with
// transp x body where transp > 1e-5 (refracted by Snell's law, or on total internal
// reflection added to the reflected one), the mirrored one with reflect x specular; each only
// above the cutoff, and below maxdepth. `facing` faces the incoming ray; `entering` says
// whether it crosses into the solid (leaving it, it returns to air).
fn spawn(stack: ptr<function, array<PendingRay, TREE_ROOM>>, top: ptr<function, u32>,
         at: vec3f, facing: vec3f, entering: bool, ray: PendingRay) {
    if (ray.depth >= u32(frame.ray_tree.w)) {
        return;
    }
    let transp = material.surface.z;
    let from_index = select(material.surface.w, ray.medium.x, entering);
    let to_index = select(ray.outside.x, material.surface.w, entering);
    let cos1 = -dot(ray.direction, facing);
    var reflectivity = material.surface.y * material.specular.rgb;
    var intensity = transp * material.body.rgb;
    if (PHYSICAL) {
        let shares = physical_shares(cos1, to_index / from_index);
        reflectivity = shares[0];
        intensity *= shares[1];
    }
    if (transp > EPSILON) {
        if (any(intensity * ray.share > frame.ray_tree.xyz)) {
            let kn = from_index / to_index;
            let cos2 = 1.0 - kn * kn * (1.0 - cos1 * cos1);
            if (cos2 < 0.0) {
                reflectivity += intensity;   // total internal reflection
            } else if (*top < TREE_ROOM) {
                let bent = kn * ray.direction + (kn * cos1 - sqrt(cos2)) * facing;
                let medium = select(ray.outside.xy, vec2f(material.surface.w, material.body.w),
                                    entering);
                let outside = select(vec4f(ray.outside.zw, air()),
                                     vec4f(ray.medium, ray.outside.xy), entering);
                // (leaving a solid while in none, as Rayshade's, it stays in air)
                let nesting = select(max(ray.nesting, 1u) - 1u, ray.nesting + 1u, entering);
                (*stack)[*top] = PendingRay(at - facing * offset_at(at), bent,
                                            ray.weight * intensity, ray.share * intensity,
                                            ray.depth + 1u, medium, outside, nesting);
                *top += 1u;
            }
        }
    }
    if (any(reflectivity > vec3f(EPSILON)) && any(reflectivity * ray.share > frame.ray_tree.xyz)
            && *top < TREE_ROOM) {
        let mirrored = ray.direction - 2.0 * dot(ray.direction, facing) * facing;
        (*stack)[*top] = PendingRay(at + facing * offset_at(at), mirrored,
                                    ray.weight * reflectivity, ray.share * reflectivity,
                                    ray.depth + 1u, ray.medium, ray.outside, ray.nesting);
        *top += 1u;
    }
}

// The physical model's mirror and transmission shares at incidence cosine `cos1`: Fresnel's
// Fr, for a mirror (reflect above 0) or glass (transp above 0), and 1 - Fr (by which the
// transmitted ray's transp x body is scaled). Glass takes the ratio `relative` of the indices
// on either side, other surfaces their complex index from air; the value of reflect is not
// used, Fresnel says how much.
fn physical_shares(cos1: f32, relative: f32) -> array<vec3f, 2> {
    let glass = material.surface.z > EPSILON;
    let n = select(material.physical.xyz, vec3f(relative), glass);
    let k = select(material.extinction.xyz, vec3f(0.0), glass);
    let reflected = fresnel(cos1, n, k);
    let mirror = glass || material.surface.y > EPSILON;
    return array<vec3f, 2>(select(vec3f(0.0), reflected, mirror), 1.0 - reflected);
}

// The surface at a ray's hit: (point, normal facing the ray, entering), its material made
// the current one.
struct Surface {
    at: vec3f,
    facing: vec3f,
    entering: bool,
    colour: vec3f,   // illuminate()'s colour there: 1, or with radiosity the solution's
    textured: vec3f,   // (of which the solid textures' colour)
}

fn trace_colour(vertex: u32) -> vec3f {
    return vec3f(trace_colours[3u * vertex], trace_colours[3u * vertex + 1u],
                 trace_colours[3u * vertex + 2u]);
}

fn trace_uv(vertex: u32) -> vec2f {
    return vec2f(trace_uvs[2u * vertex], 1.0 - trace_uvs[2u * vertex + 1u]);
}

// (an exact shape's normal is its surface's own, a triangle's its corners' interpolated)
fn hit_surface(origin: vec3f, direction: vec3f, hit: Hit) -> Surface {
    let ids = bvh_slot_faces[hit.slot];
    material = materials[min(ids.y, {{MATERIAL_CAPACITY}}u - 1u)];
    let at = origin + direction * hit.t;
    let shape = slot_shape(hit.slot);
    var shading: vec3f;
    var colour = vec3f(1.0);
    if (shape != NOT_A_SHAPE) {
        shading = hit.outward * shape_normal(shape, at);
    } else {
        let corners = vec3u(trace_indices[3u * ids.x], trace_indices[3u * ids.x + 1u],
                            trace_indices[3u * ids.x + 2u]);
        shading = hit.outward * safe_normalise((1.0 - hit.u - hit.v) * vertex_normal(corners.x)
                                               + hit.u * vertex_normal(corners.y)
                                               + hit.v * vertex_normal(corners.z));
        triangle_weights = vec2f(hit.u, hit.v);
        triangle_corners = array<vec2f, 3>(trace_uv(corners.x), trace_uv(corners.y),
                                           trace_uv(corners.z));
        if (RADIOSITY) {
            colour = (1.0 - hit.u - hit.v) * trace_colour(corners.x)
                + hit.u * trace_colour(corners.y) + hit.v * trace_colour(corners.z);
        }
    }
    let entering = dot(shading, direction) < 0.0;
    // (the solid textures at the hit, after the normal is turned, as Rayshade applies them,
    // with the ray that met it)
    ray_start = vec4f(origin, 1.0);
    let textured = solid_textured(at, select(-shading, shading, entering));
    return Surface(at, textured.normal, entering, colour * textured.colour, textured.colour);
}

// illuminate()'s colour at a pixel's point: 1, or with radiosity the solution's there, found
// by a short ray into the surface from just off it (or, where that slips between two
// triangles, by the ray from the eye).
fn pixel_colour(point: vec3f, normal: vec3f) -> vec3f {
    if (!RADIOSITY) {
        return vec3f(1.0);
    }
    var start = point + normal * (2.0 * offset_at(point));
    var direction = -normal;
    var hit = nearest_hit(start, direction);
    if (hit.t >= MISSED) {
        direction = eye_ray(point);
        start = point - direction * (2.0 * offset_at(point));
        hit = nearest_hit(start, direction);
    }
    if (hit.t >= MISSED) {
        return vec3f(0.0);
    }
    let kept = material;   // (hit_surface makes the hit's material the current one)
    let colour = hit_surface(start, direction, hit).colour;
    material = kept;
    return colour;
}

// Where nothing lets light through, the ray tree is a chain: each hit's mirrored ray only,
// with the same rules as spawn() and reflected().
fn mirrored(point: vec3f, normal: vec3f, local: vec3f, view_ray: vec3f) -> vec3f {
    var colour = local;
    var weight = vec3f(1.0);
    var fogged = vec3f(1.0);   // (what the atmosphere leaves of the weight: not the cutoff's)
    var at = point;
    var facing = normal;
    var direction = view_ray;
    for (var depth = 0u; depth < u32(frame.ray_tree.w); depth++) {
        var reflectivity = material.surface.y * material.specular.rgb;
        if (PHYSICAL) {
            reflectivity = physical_shares(-dot(direction, facing), 1.0)[0];
        }
        weight *= reflectivity;
        if (!any(reflectivity > vec3f(EPSILON)) || !any(weight > frame.ray_tree.xyz)) {
            break;
        }
        direction -= 2.0 * dot(direction, facing) * facing;
        let start = at + facing * offset_at(at);
        let hit = nearest_hit(start, direction);
        if (ATMOSPHERE) {
            let air = atmospheric(start, direction, min(hit.t, FAR_AWAY));
            colour += weight * fogged * unlit_share() * air.added;
            fogged *= air.scale;
        }
        if (hit.t >= MISSED) {
            colour += weight * fogged * unlit_share() * output.background.rgb;
            break;
        }
        let surface = hit_surface(start, direction, hit);
        at = surface.at;
        facing = surface.facing;
        colour += weight * fogged * illuminate_from(at, facing, surface.colour, -direction);
    }
    return colour;
}

// The pixel's colour down Rayshade's ray tree, from its local colour at the primary point
// (entered from the eye's side): each ray's hit lit by the one model seen along the ray, with
// its own shadows, weighted by the ray's share and by extinct^distance inside a solid; a ray
// that meets nothing sees the background. A ray in air goes through the atmosphere: what it
// brings back (its hit's colour and its own rays') scaled, the effects' colour added.
fn reflected(point: vec3f, normal: vec3f, local: vec3f) -> vec3f {
    let view_ray = eye_ray(point);
    if (!TRANSPARENT) {   // a chain of mirrors, no tree: no stack to keep
        return mirrored(point, normal, local, view_ray);
    }
    var colour = local;
    var stack: array<PendingRay, TREE_ROOM>;
    var top = 0u;
    spawn(&stack, &top, point, normal, true,
          PendingRay(point, view_ray, vec3f(1.0), vec3f(1.0), 0u, air(), vec4f(air(), air()),
                     0u));
    while (top > 0u) {
        top -= 1u;
        let ray = stack[top];
        let hit = nearest_hit(ray.origin, ray.direction);
        let travelled = min(hit.t, FAR_AWAY);
        var weight = ray.weight * select(1.0, pow(ray.medium.y, travelled), ray.medium.y != 1.0);
        if (ATMOSPHERE && ray.nesting == 0u) {
            let air = atmospheric(ray.origin, ray.direction, travelled);
            colour += weight * unlit_share() * air.added;
            weight *= air.scale;
        }
        if (hit.t >= MISSED) {
            colour += weight * unlit_share() * output.background.rgb;
            continue;
        }
        let surface = hit_surface(ray.origin, ray.direction, hit);
        colour += weight * illuminate_from(surface.at, surface.facing, surface.colour,
                                           -ray.direction);
        spawn(&stack, &top, surface.at, surface.facing, surface.entering,
              PendingRay(surface.at, ray.direction, weight, ray.share, ray.depth, ray.medium,
                         ray.outside, ray.nesting));
    }
    return colour;
}


// Where a shadow ray goes (unit way, and length) to the light, `distance` along
// `to_light` from it: there, or for an extended light (radius in attenuation.w) at the
// sample's point of the square its radius each way across that way (Rayshade's extended.c).
fn shadow_aim(to_light: vec3f, distance: f32, light: Light) -> vec4f {
    let radius = light.attenuation.w;
    if (radius <= 0.0) {
        return vec4f(to_light, distance);
    }
    let helper = select(vec3f(1.0, 0.0, 0.0), vec3f(0.0, 1.0, 0.0), abs(to_light.x) > 0.9);
    let across = normalize(cross(to_light, helper));
    let aimed = to_light * distance + radius * (frame.sample_point.x * across
                                                + frame.sample_point.y * cross(to_light, across));
    let span = length(aimed);
    return vec4f(aimed / span, span);
}

// Rayshade's shadows (shadow.c): a shadow ray to each light, none for a light with `noshadow`
// or from a surface with `noshadow`; through a transparent surface the light goes on, scaled
// by its transp x body colour, and by extinct^distance between entering a solid and leaving it
// (Rayshade's default, shadowtransp). The ray starts offset_at() the point off the surface, on
// the light's side of it (behind it for a translucent surface's lights behind), and stops its
// own offset short of a point light.
fn light_visibility(point: vec3f, normal: vec3f, to_light: vec3f, distance: f32,
                    light: Light) -> vec3f {
    // (a point turned away from the light gets none of it, unless it lets it through)
    let facing = dot(normal, to_light) > 0.0;
    let through = TRANSLUCENT
        && any(material.translucent.rgb + material.transmitted.rgb > vec3f(0.0));
    if (light.cone.z == 0.0 || material.surface.x == 0.0 || !(facing || through)) {
        return vec3f(1.0);
    }
    // (an extended light's shadow rays aim at this sample's point of its square)
    let aim = shadow_aim(to_light, distance, light);
    let way = aim.xyz;
    let span = aim.w;
    let offset = offset_at(point);
    var origin = point + select(-normal, normal, facing) * offset;
    // (stopping short of a point light by its own offset: a light on a surface is not behind it)
    var reach = span - offset - select(0.0, offset_at(point + way * span),
                                           light.position.w != f32(LIGHT_DIRECTIONAL));
    if (!TRANSPARENT) {   // any hit will do
        return select(vec3f(1.0), vec3f(0.0), occluded(origin, way, reach));
    }
    var seen = vec3f(1.0);
    var inside = vec3f(1.0);   // the extincts of the solids the ray is in, the innermost first
    let shading = material;
    // Through every transparent surface the ray meets. A ray that meets more than
    // MAX_SHADOW_CROSSINGS, or whose loop llvmpipe cuts short, is blocked (never lit), and its
    // pixel is counted with those cut short (the frame warns of them).
    var done = false;
    for (var crossing = 0u; crossing < MAX_SHADOW_CROSSINGS; crossing++) {
        let hit = nearest_hit(origin, way);
        if (hit.t >= reach) {
            done = true;
            break;
        }
        // (as Rayshade's shadow.c, a surface opaque before its textures blocks the light)
        let opaque = materials[min(bvh_slot_faces[hit.slot].y,
                                   {{MATERIAL_CAPACITY}}u - 1u)].surface.z < EPSILON;
        let surface = hit_surface(origin, way, hit);
        if (opaque || material.surface.z < EPSILON) {
            seen = vec3f(0.0);
            done = true;
            break;
        }
        seen *= pow(inside.x, hit.t) * material.surface.z * material.body.rgb;
        inside = select(vec3f(inside.yz, 1.0), vec3f(material.body.w, inside.xy),
                        surface.entering);
        let step = offset_at(surface.at);
        origin = surface.at + way * step;
        reach -= hit.t + step;
        if (all(seen < vec3f(EPSILON))) {
            seen = vec3f(0.0);
            done = true;
            break;
        }
    }
    if (!done) {
        seen = vec3f(0.0);
        atomicAdd(&loop_limit_hits, 1u);
    }
    material = shading;
    return seen;
}

// What a pixel sees: the raster pass's point and normal, but where that is the surface of an
// object in a solid (the raster modes draw their union), the nearest surface on the eye's ray
// from there; in a scene with exact shapes (whose rims no tessellation draws), the nearest
// surface on the pixel's ray from the eye (`point`: any point on that ray). `covered`:
// whether it sees anything; `colour`: the solid textures' there.
struct Seen {
    point: vec3f,
    normal: vec3f,
    covered: bool,
    colour: vec3f,
}

fn seen_surface(object: u32, point: vec3f, normal: vec3f, covered: bool) -> Seen {
    if (EYE_RAYS) {
        // from the eye, or for an orthographic camera from the eye's plane; with a lens
        // (Rayshade's focus_blur_ray) from the sample's point of it towards where the pixel's
        // pinhole ray is the focal distance from the eye
        var view_ray = eye_ray(point);
        var start = point + view_ray * dot(frame.eye.xyz - point, view_ray);
        if (frame.lens.w > 0.0) {
            start = frame.eye.xyz + frame.lens.xyz;
            view_ray = safe_normalise(frame.lens.w * safe_normalise(point - frame.eye.xyz)
                                      - frame.lens.xyz);
        }
        let hit = nearest_hit(start, view_ray);
        if (hit.t >= MISSED) {
            return Seen(point, vec3f(0.0), false, vec3f(1.0));
        }
        let surface = hit_surface(start, view_ray, hit);
        return Seen(surface.at, surface.facing, true, surface.textured);
    }
    if (!SOLIDS || !covered || !in_a_solid(object)) {
        ray_start = vec4f(0.0);   // (the eye's ray)
        let textured = solid_textured(point, normal);
        return Seen(point, textured.normal, covered, textured.colour);
    }
    let view_ray = eye_ray(point);
    let start = point - view_ray * (2.0 * offset_at(point));
    let hit = nearest_hit(start, view_ray);
    if (hit.t >= MISSED) {
        return Seen(point, vec3f(0.0), false, vec3f(1.0));
    }
    let surface = hit_surface(start, view_ray, hit);
    return Seen(surface.at, surface.facing, true, surface.textured);
}
