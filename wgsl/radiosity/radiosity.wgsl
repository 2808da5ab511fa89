//! import bvh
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

// A patch: the triangle whose elements it shoots for, ELEMENTS_PER_PATCH places of
// `elements` of which it fills the first normal.w (it is cut 2 or 4 a side).
struct Patch {
    a: vec4f,            // corners; a.w the area
    b: vec4f,
    c: vec4f,
    normal: vec4f,
}

fn element_count(index: u32) -> u32 {
    return u32(patches[index].normal.w);
}

struct Solve {
    count: u32,          // element places (patches x ELEMENTS_PER_PATCH); the passes use patches
    samples: u32,        // points on a near shooter
    occluders: u32,      // triangles in `occluders`
    patches: u32,
    group_size: u32,     // occluders a group (the last may have fewer)
    groups: u32,         // at most 32: a bit each in a pair's blockers()
}

// The shooters of one pass: every patch whose unshot energy is at least SHOOT_SHARE of the
// most, MAX_SHOOTERS at most, and no more than the shots left in the budget.
struct Shots {
    count: u32,          // shooters in this pass
    total: u32,          // shots so far
    budget: u32,         // shots left to take (set by the host)
    new_count: u32,      // of this pass's shooters, those whose factors are to be cast
    factor_groups: vec4u,  // the factor pass's workgroups (x, y, z), for its indirect dispatch
    deferred_groups: vec4u,  // trace_deferred's workgroups, for its indirect dispatch
    shooting: array<vec4f, MAX_SHOOTERS>,   // each shooter's unshot radiosity, taken from it
    shooter: array<u32, MAX_SHOOTERS>,
    new_shooter: array<u32, MAX_SHOOTERS>,  // the slots (in `shooter`) of those to be cast
}

@group({{radiosity}}) @binding({{radiosity.solve}}) var<uniform> solve: Solve;
@group({{radiosity}}) @binding({{radiosity.elements}}) var<storage, read> elements: array<Element>;
@group({{radiosity}}) @binding({{radiosity.radiosity}}) var<storage, read_write> radiosity: array<vec4f>;
@group({{radiosity}}) @binding({{radiosity.unshot}}) var<storage, read_write> unshot: array<vec4f>;
@group({{radiosity}}) @binding({{radiosity.shots}}) var<storage, read_write> shots: Shots;
// The shooter's sample points as barycentric weights of its corners (stratified: the
// centroids of a regular subdivision), each standing for an equal share of its area.
@group({{radiosity}}) @binding({{radiosity.sample_weights}}) var<storage, read> sample_weights: array<vec4f>;
// Visibility queries: (origin, reach) and direction per ray; 1 where something is in the way.
@group({{radiosity}}) @binding({{radiosity.rays}}) var<storage, read> rays: array<vec4f>;
@group({{radiosity}}) @binding({{radiosity.blocked}}) var<storage, read_write> blocked: array<u32>;
@group({{radiosity}}) @binding({{radiosity.patches}}) var<storage, read> patches: array<Patch>;
// Form factors from shooters to every element, a row of FACTOR_BLOCKS vec4us for each
// receiving patch (its elements', 8 to a vec4u as 16-bit floats: a factor's 11 bits are
// within 0.05% of it, and twice as many patches keep theirs). Where they fit, a row for every patch, cast at its first
// shot and kept (a patch shoots again as light comes back to it), and whether a patch has its
// row yet; else a row for each of a pass's shooters, cast again each pass.
@group({{radiosity}}) @binding({{radiosity.factors}}) var<storage, read_write> factors: array<vec4u>;
@group({{radiosity}}) @binding({{radiosity.factored}}) var<storage, read_write> factored: array<u32>;
// The patches just cut into new elements, whose factors are cast again (recast_factors).
@group({{radiosity}}) @binding({{radiosity.refined}}) var<storage, read> refined: array<u32>;
// The pairs (as cast_factors numbers them) whose every element the factor pass leaves to
// trace_deferred: how many near shooters' pairs, and how many undecided far ones, then the
// list's DEFERRED_CAPACITY places (a pass's every pair), the near ones from the front, the
// undecided ones from the back (each kind together, as its lanes take as long).
@group({{radiosity}}) @binding({{radiosity.deferred}}) var<storage, read_write> deferred: array<atomic<u32>>;
// The scene's triangles that can block a ray (Elements.occluders), each its first corner and
// its two edges from it, in groups of solve.group_size near each other; each group its
// bounds' low and high corners and, for a group of one, its plane (unit normal, offset;
// else 0).
@group({{radiosity}}) @binding({{radiosity.occluders}}) var<storage, read> occluders: array<vec4f>;
@group({{radiosity}}) @binding({{radiosity.occluder_groups}}) var<storage, read> occluder_groups: array<vec4f>;
override KEEP_FACTORS: bool = false;
// The rows of `factors`: every patch's where KEEP_FACTORS, else the most shooters a pass.
override FACTOR_ROWS: u32 = 1u;
override DEFERRED_CAPACITY: u32 = 1u;
const NEAR: u32 = 0u;
const UNDECIDED: u32 = 1u;

const ELEMENTS_PER_PATCH: u32 = {{ELEMENTS_PER_PATCH}}u;
const FACTOR_BLOCKS: u32 = ELEMENTS_PER_PATCH / 8u;   // (the finest level a multiple of 4)
const MAX_SHOOTERS: u32 = {{MAX_SHOOTERS}}u;
// Patches with this share of the most unshot energy shoot together: one pass over the
// receivers for many shots (each pass costs far more than a shot's factors read again).
const SHOOT_SHARE: f32 = {{SHOOT_SHARE}};
// A shooter nearer than this many times its area (squared distance) is tested for
// visibility at every point of sample_weights, a farther one at its centroid alone.
const NEAR_FIELD: f32 = 10.0;
// The probes decide for a far shooter only where it brings an element less light than this
// (pixel units; radiosity.PROBED_LIGHT): they can miss the edge of a shadow.
override PROBED_LIGHT: f32 = 0.0;
// A ray meets the occluders of its pair's groups one by one where they are at most this
// many, else it walks the hierarchy of them all.
const TESTED_ONE_BY_ONE: u32 = 32u;
// (of a point's magnitude: the rounding of a height above a plane)
const PLANE_ROUNDING: f32 = 1e-6;
const SELECT_SIZE: u32 = 256u;
var<workgroup> most_energy: array<f32, SELECT_SIZE>;
var<workgroup> listed: atomic<u32>;
var<workgroup> new_listed: atomic<u32>;

// A patch's unshot power per channel: its elements' unshot radiosity times their areas.
fn patch_power(index: u32) -> vec3f {
    var power = vec3f(0.0);
    for (var k = 0u; k < element_count(index); k++) {
        let element = index * ELEMENTS_PER_PATCH + k;
        power += unshot[element].rgb * elements[element].a.w;
    }
    return power;
}

fn energy(index: u32) -> f32 {
    let power = patch_power(index);
    return (power.r + power.g + power.b) / 3.0;
}

// One workgroup: the patches with the most unshot energy become this pass's shooters; their
// elements' unshot radiosity moves into `shots` (as each patch's, area-weighted).
@compute @workgroup_size(SELECT_SIZE)
fn select_shooters(@builtin(local_invocation_index) lane: u32) {
    if (lane == 0u) {
        atomicStore(&listed, 0u);
        atomicStore(&new_listed, 0u);
    }
    var most = 0.0;
    for (var index = lane; index < solve.patches; index += SELECT_SIZE) {
        most = max(most, energy(index));
    }
    most_energy[lane] = most;
    workgroupBarrier();
    for (var stride = SELECT_SIZE / 2u; stride > 0u; stride /= 2u) {
        if (lane < stride) {
            most_energy[lane] = max(most_energy[lane], most_energy[lane + stride]);
        }
        workgroupBarrier();
    }
    let least = most_energy[0] * SHOOT_SHARE;
    let room = min(min(MAX_SHOOTERS, shots.budget), select(FACTOR_ROWS, MAX_SHOOTERS,
                                                           KEEP_FACTORS));
    for (var index = lane; index < solve.patches; index += SELECT_SIZE) {
        let e = energy(index);
        if (e > 0.0 && e >= least) {
            let slot = atomicAdd(&listed, 1u);
            if (slot < room) {
                shots.shooter[slot] = index;
                shots.shooting[slot] = vec4f(patch_power(index) / patches[index].a.w, 0.0);
                for (var k = 0u; k < ELEMENTS_PER_PATCH; k++) {
                    unshot[index * ELEMENTS_PER_PATCH + k] = vec4f(0.0);
                }
                if (!KEEP_FACTORS || factored[index] == 0u) {
                    shots.new_shooter[atomicAdd(&new_listed, 1u)] = slot;
                    factored[index] = 1u;   // (by the factor pass, next)
                }
            }
        }
    }
    workgroupBarrier();
    if (lane == 0u) {
        atomicStore(&deferred[NEAR], 0u);
        atomicStore(&deferred[UNDECIDED], 0u);
        let count = min(atomicLoad(&listed), room);
        shots.count = count;
        shots.total += count;
        shots.budget -= count;
        shots.new_count = atomicLoad(&new_listed);
        let groups = (shots.new_count * solve.patches + 63u) / 64u;
        shots.factor_groups = vec4u(min(groups, 65535u), (groups + 65534u) / 65535u, 1u, 0u);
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

// How far off a point a visibility ray starts (along the normal), or stops short of it: a
// share of the point's own magnitude and of the side of the surface it stands for (`size`),
// what bounds the rounding of its 32-bit coordinates and of the triangle it lies on, never the
// scene's extent (as the trace mode's offset_at).
fn offset_at(point: vec3f, size: f32) -> f32 {
    let magnitude = abs(point);
    return {{RAY_OFFSET_SHARE}} * (max(max(magnitude.x, magnitude.y), magnitude.z) + size);
}

// How far each of the shooter's corners lies in front of the receiver's plane.
fn corner_heights(point: vec3f, normal: vec3f, shooter: Patch) -> vec3f {
    return vec3f(dot(normal, shooter.a.xyz - point), dot(normal, shooter.b.xyz - point),
                 dot(normal, shooter.c.xyz - point));
}

// How many of the shooter's points a receiver at `point` samples: none where it cannot see
// the shooter (wholly behind the receiver, or facing away from it), every point of
// sample_weights where the shooter is near, else its centroid alone.
fn sample_count(point: vec3f, normal: vec3f, shooter: Patch) -> u32 {
    let centre = (shooter.a.xyz + shooter.b.xyz + shooter.c.xyz) / 3.0;
    let to_centre = centre - point;
    let heights = corner_heights(point, normal, shooter);
    let facing = dot(shooter.normal.xyz, point - centre) > 0.0;
    let seen = facing && max(max(heights.x, heights.y), heights.z) > 0.0;
    let near = seen && dot(to_centre, to_centre) < NEAR_FIELD * shooter.a.w;
    return select(select(0u, 1u, seen), solve.samples, near);
}

// Whether nothing lies between `origin` (off a receiver) and a point of a shooter facing
// `normal`, standing for a surface `size` a side: the ray stops as far off the shooter, along
// its normal, as it started off the receiver (not a distance along the ray, which leaves a
// ray that reaches the shooter at a grazing angle within rounding of its plane).
// Only the groups of occluders in `blocking` are met (blockers()).
fn sees(origin: vec3f, point: vec3f, normal: vec3f, size: f32, blocking: u32) -> bool {
    let ray = point + normal * offset_at(point, size) - origin;
    let reach = length(ray);
    return !occluded(origin, ray / max(reach, 1e-30), reach, blocking);
}

// Whether the ray meets the occluder at 0 < t < reach, either side (bvh.wgsl's watertight
// test: no ray slips between two that share an edge).
fn meets_occluder(index: u32, origin: vec3f, direction: vec3f, reach: f32) -> bool {
    return triangle_crossing(occluders[3u * index].xyz, occluders[3u * index + 1u].xyz,
                             occluders[3u * index + 2u].xyz, origin, direction, 0.0,
                             reach).x < MISSED;
}

// Whether an occluder of the groups in `blocking` lies on the ray before `reach`: each met
// in turn where they are few, else through the hierarchy of them all.
fn occluded(origin: vec3f, direction: vec3f, reach: f32, blocking: u32) -> bool {
    if (blocking == 0u) {
        return false;
    }
    if (countOneBits(blocking) * solve.group_size > TESTED_ONE_BY_ONE) {
        return tree_occluded(whole_tree(), origin, direction, reach);
    }
    var left = blocking;
    while (left != 0u) {
        let group = firstTrailingBit(left);
        left &= left - 1u;
        let last = min((group + 1u) * solve.group_size, solve.occluders);
        for (var k = group * solve.group_size; k < last; k++) {
            if (meets_occluder(k, origin, direction, reach)) {
                return true;
            }
        }
    }
    return false;
}

// The most and the least height above the plane (through `point`, unit `normal`) of the
// box from `low` to `high`.
fn box_heights(point: vec3f, normal: vec3f, low: vec3f, high: vec3f) -> vec2f {
    let centre = dot(normal, (low + high) / 2.0 - point);
    let spread = dot(abs(normal), (high - low) / 2.0);
    return vec2f(centre + spread, centre - spread);
}

// The groups of occluders (a bit each) that may lie across a ray between the two patches,
// by the shaft culling of Haines and Wallace (1991): not those outside the patches' bounds,
// those wholly behind one patch while the other lies wholly in front of it, nor a lone
// triangle with both patches on one side of its plane. The rays start and stop off the
// patches by their offsets: the bounds and the patches' planes are widened by as much.
fn blockers(shooter: Patch, receiver: Patch) -> u32 {
    let low = min(min(min(shooter.a.xyz, shooter.b.xyz), min(shooter.c.xyz, receiver.a.xyz)),
                  min(receiver.b.xyz, receiver.c.xyz));
    let high = max(max(max(shooter.a.xyz, shooter.b.xyz), max(shooter.c.xyz, receiver.a.xyz)),
                   max(receiver.b.xyz, receiver.c.xyz));
    let size = max(abs(low), abs(high));
    let extent = high - low;
    let magnitude = max(max(size.x, size.y), size.z);
    let margin = 2.0 * {{RAY_OFFSET_SHARE}} * (magnitude + max(max(extent.x, extent.y), extent.z));
    let rounding = PLANE_ROUNDING * magnitude;
    let to_receiver = corner_heights(shooter.a.xyz, shooter.normal.xyz, receiver);
    let to_shooter = corner_heights(receiver.a.xyz, receiver.normal.xyz, shooter);
    let receiver_in_front = min(min(to_receiver.x, to_receiver.y), to_receiver.z) >= -rounding;
    let shooter_in_front = min(min(to_shooter.x, to_shooter.y), to_shooter.z) >= -rounding;
    var found = 0u;
    for (var group = 0u; group < solve.groups; group++) {
        let group_low = occluder_groups[3u * group].xyz;
        let group_high = occluder_groups[3u * group + 1u].xyz;
        if (any(group_low > high + margin) || any(group_high < low - margin)) {
            continue;
        }
        if ((receiver_in_front && box_heights(shooter.a.xyz, shooter.normal.xyz, group_low,
                                              group_high).x < -margin)
            || (shooter_in_front && box_heights(receiver.a.xyz, receiver.normal.xyz, group_low,
                                                group_high).x < -margin)) {
            continue;
        }
        let plane = occluder_groups[3u * group + 2u];
        if (dot(plane.xyz, plane.xyz) > 0.0) {
            let shooter_heights = vec3f(dot(plane.xyz, shooter.a.xyz), dot(plane.xyz, shooter.b.xyz),
                                        dot(plane.xyz, shooter.c.xyz)) - plane.w;
            let receiver_heights = vec3f(dot(plane.xyz, receiver.a.xyz),
                                         dot(plane.xyz, receiver.b.xyz),
                                         dot(plane.xyz, receiver.c.xyz)) - plane.w;
            let least = min(min(min(shooter_heights.x, shooter_heights.y), shooter_heights.z),
                            min(min(receiver_heights.x, receiver_heights.y), receiver_heights.z));
            let most = max(max(max(shooter_heights.x, shooter_heights.y), shooter_heights.z),
                           max(max(receiver_heights.x, receiver_heights.y), receiver_heights.z));
            if (least >= -rounding || most <= rounding) {
                continue;
            }
        }
        found |= 1u << group;
    }
    return found;
}

// The form factor from a receiver's differential area (at `point`, facing `normal`, standing
// for a surface `size` a side) to the shooter's triangle, where nothing is in the way: the exact unoccluded form factor times the
// share of visibility rays that arrive, one to a far shooter's centroid and one to each of a
// near one's sample points. A shooter that reaches below the receiver's plane, where the
// exact form does not hold, is a sum of discs at those points instead (Wallace et al.:
// cos_r cos_s a / (pi r^2 + a) for each point's share a of its area).
// Only the groups of occluders in `blocking` are met (0: as if nothing were in the way).
fn form_factor(point: vec3f, normal: vec3f, size: f32, shooter: Patch, blocking: u32) -> f32 {
    let heights = corner_heights(point, normal, shooter);
    let samples = sample_count(point, normal, shooter);
    let near = samples > 1u;
    let share = shooter.a.w / f32(max(samples, 1u));
    let origin = point + normal * offset_at(point, size);
    var disc_sum = 0.0;
    var arriving = 0u;
    for (var s = 0u; s < samples; s++) {
        let w = select(vec3f(1.0 / 3.0), sample_weights[s].xyz, near);
        let sample_point = w.x * shooter.a.xyz + w.y * shooter.b.xyz + w.z * shooter.c.xyz;
        let to_sample = sample_point - point;
        let distance2 = dot(to_sample, to_sample);
        let distance = sqrt(distance2);
        let direction = to_sample / max(distance, 1e-30);
        let cos_receiver = dot(normal, direction);
        let cos_shooter = -dot(shooter.normal.xyz, direction);
        if (cos_receiver > 0.0 && cos_shooter > 0.0
            && sees(origin, sample_point, shooter.normal.xyz, sqrt(share), blocking)) {
            disc_sum += cos_receiver * cos_shooter * share / (3.14159265 * distance2 + share);
            arriving += 1u;
        }
    }
    // (within rounding: a shared edge lies in the receiver's plane)
    if (arriving > 0u && min(min(heights.x, heights.y), heights.z) >= -1e-3 * sqrt(shooter.a.w)) {
        return triangle_factor(point, normal, shooter) * f32(arriving) / f32(samples);
    }
    return disc_sum;
}

// The row of a pass's shooter in `factors`.
fn factor_row(slot: u32) -> u32 {
    return select(slot, shots.shooter[slot], KEEP_FACTORS);
}

fn element_factor(element: u32, shooter: Patch, blocking: u32) -> f32 {
    return form_factor(elements[element].centre.xyz, elements[element].normal.xyz,
                       sqrt(elements[element].a.w), shooter, blocking);
}

// Whether nothing lies between the element's centre and the shooter's centroid (a far
// shooter's one visibility ray).
fn sees_centroid(element: u32, shooter: Patch, blocking: u32) -> bool {
    let point = elements[element].centre.xyz;
    let origin = point + elements[element].normal.xyz * offset_at(point, sqrt(elements[element].a.w));
    return sees(origin, (shooter.a.xyz + shooter.b.xyz + shooter.c.xyz) / 3.0, shooter.normal.xyz,
                sqrt(shooter.a.w), blocking);
}

// The form factors from the receiving patch's elements to the shooter (none to itself),
// into the given row of `factors`.
fn cast_row(row: u32, shooter: u32, receiver: u32) {
    let shooting_patch = patches[shooter];
    let first = receiver * ELEMENTS_PER_PATCH;
    let at = (row * solve.patches + receiver) * FACTOR_BLOCKS;
    let blocking = blockers(shooting_patch, patches[receiver]);
    for (var b = 0u; b < (element_count(receiver) + 7u) / 8u; b++) {
        var packed = vec4u(0u);
        if (shooter != receiver) {
            for (var k = 0u; k < 4u; k++) {
                let e = first + 8u * b + 2u * k;
                packed[k] = pack2x16float(vec2f(element_factor(e, shooting_patch, blocking),
                                                element_factor(e + 1u, shooting_patch, blocking)));
            }
        }
        factors[at + b] = packed;
    }
}

// Whether any of `seen`'s corners is in front of the plane of `viewer` (else no point of
// `viewer` sees `seen`, and no point of `seen` is seen by `viewer`'s front: form_factor gives
// every element of the one nothing from the other).
fn in_front(viewer: Patch, seen: Patch) -> bool {
    let heights = corner_heights(viewer.a.xyz, viewer.normal.xyz, seen);
    return max(max(heights.x, heights.y), heights.z) > 0.0;
}

// A receiving patch's probes, the elements whose rays decide for all of a far shooter's
// (for a patch cut 4 x 4, its three corner elements and its middle one; else all of them).
const PROBES = array<u32, 4>({{PROBES}});

fn defer(kind: u32, pair: u32) {
    let place = atomicAdd(&deferred[kind], 1u);
    atomicStore(&deferred[2u + select(place, DEFERRED_CAPACITY - 1u - place, kind == UNDECIDED)],
                pair);
}

// One invocation for each pair of a shooter to be cast and a receiving patch. One pair an
// invocation keeps each invocation's loops short: llvmpipe ends a shader's loops, silently,
// after 65535 iterations in all. A far shooter's factors are its elements' unoccluded ones
// times their visibility, one ray each from the centre: the probes' rays decide for every
// element where they agree. Pairs with a near shooter, and those whose probes disagree, are
// listed for trace_deferred, which traces each element's own rays, one invocation a pair of
// elements: in one pass here a lane with 16 rays an element to trace keeps the 7 beside it
// in its SIMD vector waiting.
@compute @workgroup_size(64)
fn cast_factors(@builtin(global_invocation_id) id: vec3u) {
    let pair = id.x + id.y * 65535u * 64u;
    if (pair >= shots.new_count * solve.patches) {
        return;
    }
    let slot = shots.new_shooter[pair / solve.patches];
    let row = factor_row(slot);
    let shooter = shots.shooter[slot];
    let receiver = pair % solve.patches;
    let shooting_patch = patches[shooter];
    let count = element_count(receiver);
    let first = receiver * ELEMENTS_PER_PATCH;
    let at = (row * solve.patches + receiver) * FACTOR_BLOCKS;
    if (shooter == receiver || !in_front(patches[receiver], shooting_patch)
        || !in_front(shooting_patch, patches[receiver])) {
        for (var b = 0u; b < FACTOR_BLOCKS; b++) {
            factors[at + b] = vec4u(0u);
        }
        return;
    }
    var unoccluded = array<f32, ELEMENTS_PER_PATCH>();
    var near = false;
    var most = 0.0;   // the largest unoccluded factor
    for (var e = 0u; e < count; e++) {
        let element = elements[first + e];
        near = near || sample_count(element.centre.xyz, element.normal.xyz, shooting_patch) > 1u;
        unoccluded[e] = element_factor(first + e, shooting_patch, 0u);
        most = max(most, unoccluded[e]);
    }
    let lit = most > 0.0;   // whether any element gets light, unoccluded
    // the most light this shot can bring an element, in pixel units (a patch shoots less,
    // mostly, each later time its factors are used again)
    let brightest = elements[first].reflectance.rgb * shots.shooting[slot].rgb * most;
    let bright = !(max(max(brightest.r, brightest.g), brightest.b) < PROBED_LIGHT);
    // (none in the way: every element its unoccluded factor, without a ray)
    let blocking = select(0u, blockers(shooting_patch, patches[receiver]), lit);
    if (near && blocking != 0u) {
        defer(NEAR, pair);
        return;
    }
    var seen = 0u;
    var hidden = 0u;
    for (var p = 0u; p < 4u; p++) {
        let e = select(PROBES[p], p, count <= 4u);
        if (unoccluded[e] > 0.0) {
            if (sees_centroid(first + e, shooting_patch, blocking)) {
                seen++;
            } else {
                hidden++;
                unoccluded[e] = 0.0;
            }
        }
    }
    // (a patch cut 2 x 2 or not at all has probed every element)
    let probed = count <= 4u;
    let decided = probed || !lit || blocking == 0u
        || (!bright && seen + hidden > 0u && (seen == 0u || hidden == 0u));
    if (!decided) {
        defer(UNDECIDED, pair);
        return;
    }
    let visible = select(0.0, 1.0, hidden == 0u || probed);
    for (var b = 0u; b < (count + 7u) / 8u; b++) {
        var packed = vec4u(0u);
        for (var k = 0u; k < 4u; k++) {
            let e = 8u * b + 2u * k;
            packed[k] = pack2x16float(visible * vec2f(unoccluded[e], unoccluded[e + 1u]));
        }
        factors[at + b] = packed;
    }
}

// trace_deferred's workgroups, one for each 8 pairs listed.
@compute @workgroup_size(1)
fn size_deferred() {
    let groups = (atomicLoad(&deferred[NEAR]) + atomicLoad(&deferred[UNDECIDED]) + 7u) / 8u;
    shots.deferred_groups = vec4u(min(groups, 65535u), (groups + 65534u) / 65535u, 1u, 0u);
}

// The factors of the pairs the factor pass left, each element traced with its own rays:
// one invocation for each pair of elements of a listed pair (8 a pair).
@compute @workgroup_size(64)
fn trace_deferred(@builtin(global_invocation_id) id: vec3u) {
    let index = id.x + id.y * 65535u * 64u;
    let place = index / 8u;
    let near = atomicLoad(&deferred[NEAR]);
    if (place >= near + atomicLoad(&deferred[UNDECIDED])) {
        return;
    }
    let pair = atomicLoad(&deferred[2u + select(DEFERRED_CAPACITY - 1u - (place - near), place,
                                               place < near)]);
    let slot = shots.new_shooter[pair / solve.patches];
    let receiver = pair % solve.patches;
    let e = 2u * (index % 8u);
    if (e >= element_count(receiver)) {
        return;
    }
    let shooting_patch = patches[shots.shooter[slot]];
    // (the same for the 8 invocations of a pair, side by side in a SIMD vector)
    let blocking = blockers(shooting_patch, patches[receiver]);
    let element = receiver * ELEMENTS_PER_PATCH + e;
    let at = (factor_row(slot) * solve.patches + receiver) * FACTOR_BLOCKS + e / 8u;
    factors[at][(e % 8u) / 2u] = pack2x16float(vec2f(
        element_factor(element, shooting_patch, blocking),
        element_factor(element + 1u, shooting_patch, blocking)));
}

// One invocation for each pair of a patch that has shot and a patch just cut anew: the
// factors to its new elements (where factors are kept; else each pass casts them anyway).
@compute @workgroup_size(64)
fn recast_factors(@builtin(global_invocation_id) id: vec3u) {
    let pair = id.x + id.y * 65535u * 64u;
    if (!KEEP_FACTORS || pair >= solve.patches * arrayLength(&refined)) {
        return;
    }
    let shooter = pair % solve.patches;
    if (factored[shooter] == 1u) {
        cast_row(shooter, shooter, refined[pair / solve.patches]);
    }
}

// Every patch's elements receive from each of the pass's shooters: rho F (the shooter's
// unshot radiosity), into their radiosity and their own unshot. One invocation a receiving
// patch, its factors FACTOR_BLOCKS vec4us of a row.
@compute @workgroup_size(64)
fn shoot(@builtin(global_invocation_id) id: vec3u) {
    let receiver = id.x + id.y * 65535u * 64u;
    if (receiver >= solve.patches) {
        return;
    }
    let count = element_count(receiver);
    // (every loop over the elements of constant length, unrolled: llvmpipe keeps `gathered`
    // in registers only where it is indexed by constants; the places past `count` gather
    // what is never used)
    var gathered = array<vec3f, ELEMENTS_PER_PATCH>();
    for (var k = 0u; k < shots.count; k++) {
        let row = (factor_row(k) * solve.patches + receiver) * FACTOR_BLOCKS;
        let shooting = shots.shooting[k].rgb;
        for (var b = 0u; b < FACTOR_BLOCKS; b++) {
            let packed = factors[row + b];
            for (var k = 0u; k < 4u; k++) {
                let factor = unpack2x16float(packed[k]);
                gathered[8u * b + 2u * k] += shooting * factor.x;
                gathered[8u * b + 2u * k + 1u] += shooting * factor.y;
            }
        }
    }
    let first = receiver * ELEMENTS_PER_PATCH;
    for (var e = 0u; e < ELEMENTS_PER_PATCH; e++) {
        if (e < count) {
            let gained = vec4f(elements[first + e].reflectance.rgb * gathered[e], 0.0);
            radiosity[first + e] += gained;
            unshot[first + e] += gained;
        }
    }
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
