//! import lighting_bindings
// Rayshade's noise (libtext's noise.c and textaux.c): Robert Skinner's Perlin-style Noise3,
// its vector-valued DNoise3, and the sums of octaves on them (Chaos, fBm, VfBm), over
// Rayshade's own tables (hashTable and RTable), which solid_textures holds at fixed places.
// Its twin, the reference the tests trust, is wgshade/model/noise.py. Rayshade's lattice point
// is (int)(p + 1e6); here floor(p) plus 1e6 as an integer, so that 32 bits keep the fraction.
{{TEXTURE_LAYOUT}}
const LATTICE_OFFSET: i32 = 1000000;

// (always in the buffer's head, which a uniform holds: see texture_value, textures.wgsl)
fn noise_table(index: u32) -> u32 {
    let at = NOISE_HASH + index;
    return u32(texture_head[at / 4u][at % 4u]);
}

fn noise_random(index: u32) -> f32 {
    let at = NOISE_RANDOM + index;
    return texture_head[at / 4u][at % 4u];
}

// The point's lattice cell (offset as Rayshade's), its fraction in the cell, and the s-curves.
struct Lattice {
    cell: vec3u,
    fraction: vec3f,
    s: vec3f,
}

fn lattice(point: vec3f) -> Lattice {
    let below = floor(point);
    let fraction = point - below;
    let cell = bitcast<vec3u>(vec3i(below) + vec3i(LATTICE_OFFSET));
    return Lattice(cell, fraction, fraction * fraction * (3.0 - 2.0 * fraction));
}

// Hash3d(a, b, c) & 0xFF of the corner `corner` (bit k: one step along axis k).
fn corner_hash(cell: vec3u, corner: vec3u) -> u32 {
    let c = (cell + corner) & vec3u(0xfffu);
    return noise_table(noise_table(noise_table(c.x) ^ c.y) ^ c.z) & 0xffu;
}

fn corner_weight(l: Lattice, corner: vec3u) -> f32 {
    let w = select(1.0 - l.s, l.s, corner == vec3u(1u));
    return w.x * w.y * w.z;
}

// INCRSUM: R[m]/2 + R[m+1] x + R[m+2] y + R[m+3] z, unweighted.
fn incrsum(m: u32, offset: vec3f) -> f32 {
    return noise_random(m) * 0.5 + noise_random(m + 1u) * offset.x
        + noise_random(m + 2u) * offset.y + noise_random(m + 3u) * offset.z;
}

fn corner_of(index: u32) -> vec3u {
    return vec3u(index & 1u, (index >> 1u) & 1u, (index >> 2u) & 1u);
}

fn noise3(point: vec3f) -> f32 {
    let l = lattice(point);
    var sum = 0.0;
    for (var index = 0u; index < 8u; index++) {
        let corner = corner_of(index);
        sum += corner_weight(l, corner)
            * incrsum(corner_hash(l.cell, corner), l.fraction - vec3f(corner));
    }
    return sum;
}

fn dnoise3(point: vec3f) -> vec3f {
    let l = lattice(point);
    var sum = vec3f(0.0);
    for (var index = 0u; index < 8u; index++) {
        let corner = corner_of(index);
        let m = corner_hash(l.cell, corner);
        let offset = l.fraction - vec3f(corner);
        sum += corner_weight(l, corner)
            * vec3f(incrsum(m, offset), incrsum(m + 4u, offset), incrsum(m + 8u, offset));
    }
    return sum;
}

// Chaos: the sum over octaves of Noise3(2^k p) / 2^k.
fn chaos(point: vec3f, octaves: u32) -> f32 {
    var p = point;
    var s = 1.0;
    var sum = 0.0;
    for (var octave = 0u; octave < octaves; octave++) {
        sum += noise3(p) * s;
        s *= 0.5;
        p *= 2.0;
    }
    return sum;
}

// fBm: the sum over octaves of omega^k Noise3(lambda^k p).
fn fbm(point: vec3f, omega: f32, lambda: f32, octaves: u32) -> f32 {
    var p = point;
    var o = 1.0;
    var sum = 0.0;
    for (var octave = 0u; octave < octaves; octave++) {
        sum += o * noise3(p);
        p *= lambda;
        o *= omega;
    }
    return sum;
}

// VfBm: fBm of DNoise3, stopped once omega^k falls below Rayshade's EPSILON.
fn vfbm(point: vec3f, omega: f32, lambda: f32, octaves: u32) -> vec3f {
    var p = point;
    var o = 1.0;
    var sum = vec3f(0.0);
    for (var octave = 0u; octave < octaves; octave++) {
        sum += o * dnoise3(p);
        o *= omega;
        if (o < 1e-5) {
            break;
        }
        p *= lambda;
    }
    return sum;
}
