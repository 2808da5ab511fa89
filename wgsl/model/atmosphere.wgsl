//! import lighting_bindings, noise
// Rayshade's atmospheric effects (atmosphere.c, fog.c, mist.c, fogdeck.c) on the colour a ray
// in air brings back from `distance` along it, per channel: colour -> scale * colour + added,
// the effects of frame.effects one after another. Their numpy twins are
// wgshade/model/atmosphere.py's. The trace mode applies them to each ray in air, the deferred
// output to the eye's ray; scenes without them fold it all away.
override ATMOSPHERE: bool = false;

// Where Rayshade puts a ray that meets nothing (vector.h).
const FAR_AWAY: f32 = 1e14;
const ATMOSPHERE_EPSILON: f32 = 1e-5;
const LN_HALF: f32 = -0.69314718;
const FOG: f32 = 0.0;
const MIST: f32 = 1.0;

struct Atmospheric {
    scale: vec3f,
    added: vec3f,
}

// Rayshade's ExpAtten per channel: exp(ln(1/2) distance / trans), 0 where trans is below
// EPSILON or the exponent below -10 (or not a number).
fn exp_atten(distance: vec3f, trans: vec3f) -> vec3f {
    let exponent = LN_HALF * distance / max(trans, vec3f(ATMOSPHERE_EPSILON));
    return select(vec3f(0.0), exp(max(exponent, vec3f(-10.0))),
                  trans >= vec3f(ATMOSPHERE_EPSILON) & exponent >= vec3f(-10.0));
}

// Rayshade's PAChaos: the sum over octaves of |Noise3(2^k p)| / 2^k.
fn pa_chaos(point: vec3f, octaves: u32) -> f32 {
    var p = point;
    var s = 1.0;
    var sum = 0.0;
    for (var octave = 0u; octave < octaves; octave++) {
        sum += abs(noise3(p)) * s;
        s *= 0.5;
        p *= 2.0;
    }
    return sum;
}

// How far through one effect's fog a ray reaches (per channel, over its trans), and 1 where
// the effect leaves it alone: mist's length weighted by its density integrated over height,
// a fog deck's length beyond its plane over its noise's density.
fn effect_atten(effect: u32, origin: vec3f, direction: vec3f, distance: f32) -> vec3f {
    let head = frame.effects[4u * effect];
    let trans = frame.effects[4u * effect + 2u].xyz;
    if (head.x == FOG) {
        return exp_atten(vec3f(distance), trans);
    }
    if (head.x == MIST) {   // (zero, 1 / scale)
        let end = origin.z + distance * direction.z;
        let rise = head.z * (end - origin.z);
        // (the exponents kept finite: beyond, the mist is whole either way)
        let low = exp(min(head.y - origin.z * head.z, 80.0));
        let high = exp(min(head.y - end * head.z, 80.0));
        let density = select(high, (low - high) / rise, abs(rise) > ATMOSPHERE_EPSILON);
        return exp_atten(vec3f(distance * density), trans);
    }
    // a fog deck: (altitude, offset, chaos scale), its scale vector and octaves
    let reach = (head.y - origin.z) / direction.z;
    if (abs(direction.z) < ATMOSPHERE_EPSILON || reach < ATMOSPHERE_EPSILON || reach > distance) {
        return vec3f(1.0);
    }
    let at = (origin + reach * direction) * frame.effects[4u * effect + 3u].xyz;
    let density = head.z + head.w * pa_chaos(at, u32(frame.effects[4u * effect + 1u].w));
    if (density < ATMOSPHERE_EPSILON) {
        return vec3f(1.0);
    }
    return exp_atten(vec3f(distance - reach), trans / density);
}

// The effects on a ray from `start` (in the frame's coordinates) along unit `direction` that
// ends `distance` along it.
fn atmospheric(start: vec3f, direction: vec3f, distance: f32) -> Atmospheric {
    var result = Atmospheric(vec3f(1.0), vec3f(0.0));
    if (!ATMOSPHERE) {
        return result;
    }
    let origin = start + frame.world_origin.xyz;   // (mist and fog decks are in the world's)
    for (var effect = 0u; effect < u32(frame.atmosphere.x); effect++) {
        let atten = effect_atten(effect, origin, direction, distance);
        let colour = frame.effects[4u * effect + 1u].xyz;
        result = Atmospheric(atten * result.scale, atten * result.added + (1.0 - atten) * colour);
    }
    return result;
}

// Where the eye's ray to `point` starts: the eye (the sample's point of its lens), or for an
// orthographic camera the eye's plane.
fn eye_start(point: vec3f) -> vec3f {
    if (frame.orthographic > 0.0) {
        let forward = -frame.view_direction.xyz;
        return point - forward * dot(point - frame.eye.xyz, forward);
    }
    return frame.eye.xyz + frame.lens.xyz;
}

// The eye's ray's colour at a pixel that sees `point`, or (not `covered`) the background
// `colour` along `way`, its ray's direction, through the atmosphere; `unlit` scales what it
// adds (the trace mode's later groups of lights add none).
fn seen_through_air(point: vec3f, way: vec3f, covered: bool, colour: vec3f, unlit: f32) -> vec3f {
    let start = eye_start(point);
    let span = point - start;
    let length = length(span);
    var air = atmospheric(start, way, FAR_AWAY);
    if (covered) {
        air = atmospheric(start, span / max(length, 1e-30), length);
    }
    return air.scale * colour + unlit * air.added;
}
