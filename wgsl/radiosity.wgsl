// Progressive-refinement radiosity (Cohen, Chen, Wallace and Greenberg 1988) with ray-cast
// form factors (Wallace, Elmquist and Haines 1989), through bvh.wgsl's hierarchy over the
// elements' triangles. Radiosities are radiances, in pixel units, per channel.
struct Element {
    a: vec4f,            // the triangle's corners; a.w its area
    b: vec4f,
    c: vec4f,
    centre: vec4f,
    normal: vec4f,       // unit, the side it emits and receives on
    reflectance: vec4f,  // rho, the diffuse colour
}

// A patch: the triangle whose ELEMENTS_PER_PATCH elements (consecutive) it shoots for.
struct Patch {
    a: vec4f,            // corners; a.w the area
    b: vec4f,
    c: vec4f,
    normal: vec4f,
}

struct Solve {
    count: u32,          // elements
    samples: u32,        // points on a near shooter
    ray_offset: f32,     // how far off a surface a visibility ray starts
    patches: u32,
}

struct Shot {
    shooting: vec4f,     // the shooter's unshot radiosity, taken from it
    shooter: u32,
    taken: u32,          // 1 once a shooter has been chosen (and shot)
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<uniform> solve: Solve;
@group(0) @binding(1) var<storage, read> elements: array<Element>;
@group(0) @binding(2) var<storage, read_write> radiosity: array<vec4f>;
@group(0) @binding(3) var<storage, read_write> unshot: array<vec4f>;
@group(0) @binding(4) var<storage, read_write> shot: Shot;
// The shooter's sample points as barycentric weights of its corners (stratified: the
// centroids of a regular subdivision), each standing for an equal share of its area.
@group(0) @binding(5) var<storage, read> sample_weights: array<vec4f>;
// Visibility queries: (origin, reach) and direction per ray; 1 where something is in the way.
@group(0) @binding(6) var<storage, read> rays: array<vec4f>;
@group(0) @binding(7) var<storage, read_write> blocked: array<u32>;
@group(0) @binding(8) var<storage, read> patches: array<Patch>;
// The form factors from each patch that has shot to every element, kept for its next shots
// (a patch shoots again as light comes back to it), and whether a patch has them yet.
@group(0) @binding(9) var<storage, read_write> factors: array<f32>;
@group(0) @binding(10) var<storage, read_write> factored: array<u32>;
// Whether the factors fit in memory and are kept (else each shot casts its rays again).
override KEEP_FACTORS: bool = false;

const ELEMENTS_PER_PATCH: u32 = {{ELEMENTS_PER_PATCH}}u;
// A shooter nearer than this many times its area (squared distance) is tested for
// visibility at every point of sample_weights, a farther one at its centroid alone.
const NEAR_FIELD: f32 = 10.0;
const SELECT_SIZE: u32 = 256u;
var<workgroup> best_energy: array<f32, SELECT_SIZE>;
var<workgroup> best_index: array<u32, SELECT_SIZE>;

// A patch's unshot power per channel: its elements' unshot radiosity times their areas.
fn patch_power(index: u32) -> vec3f {
    var power = vec3f(0.0);
    for (var k = 0u; k < ELEMENTS_PER_PATCH; k++) {
        let element = index * ELEMENTS_PER_PATCH + k;
        power += unshot[element].rgb * elements[element].a.w;
    }
    return power;
}

fn energy(index: u32) -> f32 {
    let power = patch_power(index);
    return (power.r + power.g + power.b) / 3.0;
}

// One workgroup: the patch with the most unshot energy becomes the shooter; its elements'
// unshot radiosity moves into `shot` (as the patch's, area-weighted).
@compute @workgroup_size(SELECT_SIZE)
fn select_shooter(@builtin(local_invocation_index) lane: u32) {
    var most = -1.0;
    var chosen = 0u;
    for (var index = lane; index < solve.patches; index += SELECT_SIZE) {
        let e = energy(index);
        if (e > most) {
            most = e;
            chosen = index;
        }
    }
    best_energy[lane] = most;
    best_index[lane] = chosen;
    workgroupBarrier();
    for (var stride = SELECT_SIZE / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) {
            let other = lane + stride;
            if (best_energy[other] > best_energy[lane]) {
                best_energy[lane] = best_energy[other];
                best_index[lane] = best_index[other];
            }
        }
        workgroupBarrier();
    }
    if (lane == 0u) {
        if (KEEP_FACTORS && shot.taken == 1u) {   // the last shooter's factors are written
            factored[shot.shooter] = 1u;
        }
        shot.taken = 1u;
        let shooter = best_index[0];
        shot.shooter = shooter;
        shot.shooting = vec4f(patch_power(shooter) / patches[shooter].a.w, 0.0);
        for (var k = 0u; k < ELEMENTS_PER_PATCH; k++) {
            unshot[shooter * ELEMENTS_PER_PATCH + k] = vec4f(0.0);
        }
    }
}

// The unoccluded form factor from a differential area at `point`, facing `normal`, to the
// triangle, exactly (Lambert's contour integral: the sum over its edges of the angle each
// subtends times the cosine of the edge's plane with the normal, over 2 pi). Needs the whole
// triangle above the receiver's plane.
fn triangle_factor(point: vec3f, normal: vec3f, shooter: Patch) -> f32 {
    let corners = array<vec3f, 3>(normalize(shooter.a.xyz - point),
                                  normalize(shooter.b.xyz - point),
                                  normalize(shooter.c.xyz - point));
    var total = 0.0;
    for (var k = 0u; k < 3u; k++) {
        let from_corner = corners[k];
        let to_corner = corners[(k + 1u) % 3u];
        let across = cross(from_corner, to_corner);
        let length = length(across);
        if (length > 1e-12) {
            total += acos(clamp(dot(from_corner, to_corner), -1.0, 1.0))
                * dot(normal, across / length);
        }
    }
    return abs(total) / (2.0 * 3.14159265);
}

// The form factor from a receiver's differential area (at `point`, facing `normal`) to the
// shooter's triangle, where nothing is in the way: the exact unoccluded form factor times the
// share of visibility rays that arrive, one to a far shooter's centroid and one to each of a
// near one's sample points. A shooter that reaches below the receiver's plane, where the
// exact form does not hold, is a sum of discs at those points instead (Wallace et al.:
// cos_r cos_s a / (pi r^2 + a) for each point's share a of its area).
fn form_factor(point: vec3f, normal: vec3f, shooter: Patch) -> f32 {
    let centre = (shooter.a.xyz + shooter.b.xyz + shooter.c.xyz) / 3.0;
    let to_centre = centre - point;
    let near = dot(to_centre, to_centre) < NEAR_FIELD * shooter.a.w;
    let samples = select(1u, solve.samples, near);
    let share = shooter.a.w / f32(samples);
    let origin = point + normal * solve.ray_offset;
    var disc_sum = 0.0;
    var arriving = 0u;
    for (var s = 0u; s < samples; s++) {
        let w = select(vec3f(1.0 / 3.0), sample_weights[s].xyz, near);
        let sample_point = w.x * shooter.a.xyz + w.y * shooter.b.xyz + w.z * shooter.c.xyz;
        let offset = sample_point - point;
        let distance2 = dot(offset, offset);
        let distance = sqrt(distance2);
        let direction = offset / max(distance, 1e-30);
        let cos_receiver = dot(normal, direction);
        let cos_shooter = -dot(shooter.normal.xyz, direction);
        if (cos_receiver > 0.0 && cos_shooter > 0.0
            && !tree_occluded(whole_tree(), origin, direction,
                                 distance - 2.0 * solve.ray_offset)) {
            disc_sum += cos_receiver * cos_shooter * share / (3.14159265 * distance2 + share);
            arriving += 1u;
        }
    }
    let lowest = min(min(dot(normal, shooter.a.xyz - point), dot(normal, shooter.b.xyz - point)),
                     dot(normal, shooter.c.xyz - point));
    let facing = dot(shooter.normal.xyz, point - centre) > 0.0;
    // (within rounding: a shared edge lies in the receiver's plane)
    if (facing && lowest >= -1e-3 * sqrt(shooter.a.w)) {
        return triangle_factor(point, normal, shooter) * f32(arriving) / f32(samples);
    }
    return disc_sum;
}

// Every element but the shooter's receives from the shooter: rho F (its unshot radiosity),
// into its radiosity and its own unshot.
@compute @workgroup_size(64)
fn shoot(@builtin(global_invocation_id) id: vec3u) {
    let receiver = id.x + id.y * 65535u * 64u;
    if (receiver >= solve.count || receiver / ELEMENTS_PER_PATCH == shot.shooter) {
        return;
    }
    let element = elements[receiver];
    let kept = shot.shooter * solve.count + receiver;
    var factor: f32;
    if (KEEP_FACTORS && factored[shot.shooter] == 1u) {
        factor = factors[kept];
    } else {
        factor = form_factor(element.centre.xyz, element.normal.xyz, patches[shot.shooter]);
        if (KEEP_FACTORS) {
            factors[kept] = factor;
        }
    }
    let gained = element.reflectance.rgb * shot.shooting.rgb * factor;
    radiosity[receiver] += vec4f(gained, 0.0);
    unshot[receiver] += vec4f(gained, 0.0);
}

// Whether each query ray is blocked before its reach (direct light's shadows).
@compute @workgroup_size(64)
fn visibility(@builtin(global_invocation_id) id: vec3u) {
    let ray = id.x + id.y * 65535u * 64u;
    if (ray >= arrayLength(&blocked)) {
        return;
    }
    let start = rays[2u * ray];
    blocked[ray] = select(0u, 1u, tree_occluded(whole_tree(), start.xyz,
                                                   rays[2u * ray + 1u].xyz, start.w));
}
