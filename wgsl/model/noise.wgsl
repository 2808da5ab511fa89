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

fn noise_word(at: u32) -> u32 {
    return bitcast<u32>(texture_head[at / 4u][at % 4u]);
}

// RTable[i] = crc / 32768 - 1 from its 16-bit CRC (exact in f32).
fn noise_randoms(word: u32) -> vec2f {
    return vec2f(f32(word & 0xffffu), f32(word >> 16u)) / 32768.0 - 1.0;
}

// R[m .. m + 3] from two words of NOISE_PAIRS (word i: RTable's CRCs i and i + 1).
fn noise_random4(m: u32) -> vec4f {
    return vec4f(noise_randoms(noise_word(NOISE_PAIRS + m)),
                 noise_randoms(noise_word(NOISE_PAIRS + m + 2u)));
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

// Hash3d's first two steps for the four (x, y) corners (00, 10, 01, 11), read once each:
// hashTable[hashTable[x & 0xFFF] ^ (y & 0xFFF)]. A corner's hash is then that ^ (z & 0xFFF).
fn column_hashes(cell: vec3u) -> vec4u {
    let x = vec2u(noise_table(cell.x & 0xfffu), noise_table((cell.x + 1u) & 0xfffu));
    let y0 = cell.y & 0xfffu;
    let y1 = (cell.y + 1u) & 0xfffu;
    return vec4u(noise_table(x.x ^ y0), noise_table(x.y ^ y0), noise_table(x.x ^ y1),
                 noise_table(x.y ^ y1));
}

fn corner_weight(l: Lattice, corner: vec3u) -> f32 {
    let w = select(1.0 - l.s, l.s, corner == vec3u(1u));
    return w.x * w.y * w.z;
}

// INCRSUM: R[m]/2 + R[m+1] x + R[m+2] y + R[m+3] z, unweighted, from R[m .. m + 3].
fn incrsum(r: vec4f, offset: vec3f) -> f32 {
    return r.x * 0.5 + r.y * offset.x + r.z * offset.y + r.w * offset.z;
}

fn corner_of(index: u32) -> vec3u {
    return vec3u(index & 1u, (index >> 1u) & 1u, (index >> 2u) & 1u);
}

// The corner's hash (Hash3d(a, b, c) before its & 0xFF) from its column's.
fn corner_index(l: Lattice, columns: vec4u, corner: vec3u) -> u32 {
    return columns[corner.x + 2u * corner.y] ^ ((l.cell.z + corner.z) & 0xfffu);
}

// NOISE_CORNERS holds, for each hash index j, R[m .. m + 3] for m = hashTable[j] & 0xFF as
// NOISE_PAIRS does: Hash3d's last step and INCRSUM's table in two reads.
fn noise3(point: vec3f) -> f32 {
    let l = lattice(point);
    let columns = column_hashes(l.cell);
    var sum = 0.0;
    for (var index = 0u; index < 8u; index++) {
        let corner = corner_of(index);
        let at = NOISE_CORNERS + 2u * corner_index(l, columns, corner);
        let r = vec4f(noise_randoms(noise_word(at)), noise_randoms(noise_word(at + 1u)));
        sum += corner_weight(l, corner) * incrsum(r, l.fraction - vec3f(corner));
    }
    return sum;
}

fn dnoise3(point: vec3f) -> vec3f {
    let l = lattice(point);
    let columns = column_hashes(l.cell);
    var sum = vec3f(0.0);
    for (var index = 0u; index < 8u; index++) {
        let corner = corner_of(index);
        let m = noise_table(corner_index(l, columns, corner)) & 0xffu;
        let offset = l.fraction - vec3f(corner);
        sum += corner_weight(l, corner)
            * vec3f(incrsum(noise_random4(m), offset), incrsum(noise_random4(m + 4u), offset),
                    incrsum(noise_random4(m + 8u), offset));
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
