"""Rayshade's noise (libtext/noise.c, textaux.c) in numpy: Robert Skinner's Perlin-style Noise3
and its vector-valued DNoise3 over Rayshade's own hash and random tables, and the sums of
octaves built on them (Chaos, fBm, VfBm). The reference the tests trust; its twin is
wgsl/model/noise.wgsl, which reads the same tables (`noise_tables`).

Rayshade computes in doubles; its lattice point is the integer part of p + 1,000,000 (its
MINX), which is floor(p) + 1,000,000 for every p above -1,000,000: both twins take floor(p)
and add the offset to the integer, so that 32 bits keep the point's fraction.
"""

from __future__ import annotations

import functools

import numpy as np

HASH_SIZE = 4096          # hashTable's entries (a shuffled 0..4095)
RANDOM_SIZE = 267         # RTable's (MAXSIZE)
LATTICE_OFFSET = 1000000  # -MINX


def crc16_table() -> np.ndarray:
    """noise.c's xtab: the table of the reflected CRC-16 (polynomial 0xA001)."""
    table = np.zeros(256, np.uint32)
    for byte in range(256):
        crc = byte
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
        table[byte] = crc
    return table


def glibc_rand(seed: int, count: int) -> np.ndarray:
    """The first `count` values of glibc's rand() after srand(seed) (its TYPE_3 additive
    feedback generator, r[i] = r[i-31] + r[i-3], output r >> 1): Rayshade's nrand() is
    rand() / 0x7FFFFFFF where built with config.h's rand()."""
    r = [seed if seed != 0 else 1]
    for i in range(1, 31):
        value = (16807 * r[i - 1]) % 2147483647
        r.append(value)
    for i in range(31, 34):
        r.append(r[i - 31])
    out = []
    i = 34
    while len(out) < count + 310:
        r.append((r[i - 31] + r[i - 3]) & 0xFFFFFFFF)
        out.append(r[i] >> 1)
        i += 1
    return np.array(out[310:310 + count], np.int64)


@functools.cache
def noise_tables() -> tuple[np.ndarray, np.ndarray]:
    """(hashTable, RTable) as Rayshade's NoiseInit() makes them: 0..4095 shuffled by nrand()
    seeded with 1, and RTable[i] = Crc16 of the bytes of the double vector (0.12345 i) x 3,
    times 2/65536, less 1."""
    draws = glibc_rand(1, HASH_SIZE - 1)
    table = np.arange(HASH_SIZE, dtype=np.int64)
    for step, i in enumerate(range(HASH_SIZE - 1, 0, -1)):
        j = int(draws[step] / 2147483647.0 * HASH_SIZE)
        table[i], table[j] = table[j], table[i]
    crc_of = crc16_table()
    randoms = np.zeros(RANDOM_SIZE)
    for i in range(RANDOM_SIZE):
        crc = 0
        for byte in np.array([i * 0.12345] * 3, "<f8").tobytes():
            crc = (crc >> 8) ^ int(crc_of[(crc ^ byte) & 0xFF])
        randoms[i] = crc * (2.0 / 65536.0) - 1.0
    return table, randoms


def _lattice(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each point's lattice cell (floor, as Rayshade's (int)(p - MINX) less its offset) and
    its fraction in the cell."""
    cell = np.floor(points)
    return cell.astype(np.int64) + LATTICE_OFFSET, points - cell


def _hash(ix: np.ndarray, iy: np.ndarray, iz: np.ndarray) -> np.ndarray:
    """Hash3d(a, b, c) & 0xFF."""
    table, _ = noise_tables()
    return table[table[table[ix & 0xFFF] ^ (iy & 0xFFF)] ^ (iz & 0xFFF)] & 0xFF


def _corners(points: np.ndarray):
    """For each of a cell's 8 corners: its hash m, its weight (the s-curves' product) and the
    point's offset from it."""
    points = np.asarray(points, np.float64)
    cell, fraction = _lattice(points)
    s = fraction * fraction * (3.0 - 2.0 * fraction)
    for corner in range(8):
        step = np.array([(corner >> axis) & 1 for axis in range(3)])
        m = _hash(*np.moveaxis(cell + step, -1, 0))
        weight = np.prod(np.where(step == 1, s, 1.0 - s), axis=-1)
        yield m, weight, fraction - step


def _incrsum(m: np.ndarray, weight: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """INCRSUM: s (R[m]/2 + R[m+1] x + R[m+2] y + R[m+3] z)."""
    _, randoms = noise_tables()
    return weight * (randoms[m] * 0.5 + randoms[m + 1] * offset[..., 0]
                     + randoms[m + 2] * offset[..., 1] + randoms[m + 3] * offset[..., 2])


def noise3(points: np.ndarray) -> np.ndarray:
    """Rayshade's Noise3 at each point (..., 3)."""
    return sum(_incrsum(m, weight, offset) for m, weight, offset in _corners(points))


def dnoise3(points: np.ndarray) -> np.ndarray:
    """Rayshade's DNoise3 (..., 3): three noises from R[m], R[m+4] and R[m+8] onwards."""
    total = 0.0
    for m, weight, offset in _corners(points):
        total = total + np.stack([_incrsum(m + 4 * k, weight, offset) for k in range(3)], -1)
    return total


def chaos(points: np.ndarray, octaves: int) -> np.ndarray:
    """Chaos: sum over octaves of Noise3(2^k p) / 2^k."""
    points = np.asarray(points, np.float64)
    return sum(noise3(points * 2.0 ** k) * 0.5 ** k for k in range(octaves))


def fbm(points: np.ndarray, omega: float, lamb: float, octaves: int) -> np.ndarray:
    """fBm: sum over octaves of omega^k Noise3(lambda^k p)."""
    points = np.asarray(points, np.float64)
    return sum(omega ** k * noise3(points * lamb ** k) for k in range(octaves))


def vfbm(points: np.ndarray, omega: float, lamb: float, octaves: int) -> np.ndarray:
    """VfBm: the vector fBm of DNoise3, its octaves stopped once omega^k falls below 1e-5."""
    points = np.asarray(points, np.float64)
    total = np.zeros(points.shape)
    for k in range(octaves):
        total = total + omega ** k * dnoise3(points * lamb ** k)
        if omega ** (k + 1) < 1e-5:
            break
    return total
