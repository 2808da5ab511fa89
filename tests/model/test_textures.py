"""The numpy twins of Rayshade's noise and solid textures (wgshade/model/noise.py, textures.py),
against what their definitions give, worked out here, and (where Rayshade's source is on this
machine) against Rayshade's own noise.c and textaux.c compiled as they are."""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import subprocess

import numpy as np
import pytest

from wgshade.model import noise
from wgshade.model.textures import (
    checker_odd,
    cloud_value,
    fbm_value,
    glossed,
    mapped,
    marble_value,
    mount_index,
    sky_value,
    texture_points,
    textured,
    windy_bump,
    wood_colour,
)
from wgshade.scene.materials import Material
from wgshade.scene.textures import SolidTexture

RAYSHADE_SOURCE = "/tmp/rs/src"


def test_the_crc_table_is_the_reflected_crc16():
    table = noise.crc16_table()
    assert table[1] == 0xC0C1 and table[128] == 0xA001 and table[255] == 0x4040
    # table[a ^ b] = table[a] ^ table[b]: a CRC's table is linear
    assert all(table[a ^ b] == table[a] ^ table[b] for a in range(0, 256, 7) for b in (1, 64))


def test_rand_is_glibcs():
    libc = ctypes.CDLL("libc.so.6")
    libc.srand(1)
    assert noise.glibc_rand(1, 1000).tolist() == [libc.rand() for _ in range(1000)]


def test_the_tables_as_noise_init_makes_them():
    hashes, randoms = noise.noise_tables()
    assert sorted(hashes.tolist()) == list(range(4096))    # a shuffle of 0..4095
    # RTable[0]: the CRC of 24 zero bytes is 0, so 0 * 2/65536 - 1
    assert randoms[0] == -1.0
    # RTable[1]: the CRC of the bytes of three doubles 0.12345, worked out byte by byte
    crc = 0
    for byte in np.array([0.12345] * 3, "<f8").tobytes():
        crc ^= byte
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    assert randoms[1] == crc / 32768.0 - 1.0
    assert np.all(np.abs(randoms) <= 1.0)


def test_noise_at_a_lattice_point_is_half_its_random_value():
    """At a lattice point only its own corner weighs (s = 0) and its offset is 0: R[m]/2."""
    hashes, randoms = noise.noise_tables()
    for point in ([0, 0, 0], [3, -2, 7], [-100, 5, 1]):
        ix, iy, iz = (np.array(point) + 1000000) & 0xFFF
        m = hashes[hashes[hashes[ix] ^ iy] ^ iz] & 0xFF
        assert noise.noise3(np.array([point], float))[0] == pytest.approx(randoms[m] / 2)
        np.testing.assert_allclose(noise.dnoise3(np.array([point], float))[0],
                                   randoms[[m, m + 4, m + 8]] / 2)


def test_noise_midway_weighs_both_corners_by_half():
    """Halfway along x from a lattice point, the s-curve is 1/2: the two corners' sums
    (R[m]/2 + R[m+1] (x - corner)) weighed by 1/2 each."""
    hashes, randoms = noise.noise_tables()
    point = np.array([[2.5, 4.0, -3.0]])
    total = 0.0
    for corner, offset in ((2, 0.5), (3, -0.5)):
        ix, iy, iz = (np.array([corner, 4, -3]) + 1000000) & 0xFFF
        m = hashes[hashes[hashes[ix] ^ iy] ^ iz] & 0xFF
        total += 0.5 * (randoms[m] / 2 + randoms[m + 1] * offset)
    assert noise.noise3(point)[0] == pytest.approx(total)


def test_octave_sums():
    points = np.random.default_rng(1).uniform(-4, 4, (20, 3))
    n = noise.noise3
    np.testing.assert_allclose(noise.chaos(points, 3),
                               n(points) + n(2 * points) / 2 + n(4 * points) / 4)
    np.testing.assert_allclose(noise.fbm(points, 0.4, 2.5, 3),
                               n(points) + 0.4 * n(2.5 * points) + 0.16 * n(6.25 * points))
    d = noise.dnoise3
    np.testing.assert_allclose(noise.vfbm(points, 0.5, 2.0, 2), d(points) + 0.5 * d(2 * points))
    # the vector sum stops once omega^k is below 1e-5: 1e-3 and 1e-6 leave two octaves
    np.testing.assert_allclose(noise.vfbm(points, 1e-3, 2.0, 5),
                               d(points) + 1e-3 * d(2 * points))


@pytest.mark.skipif(not os.path.isfile(os.path.join(RAYSHADE_SOURCE, "noise.c"))
                    or shutil.which("gcc") is None, reason="Rayshade's source is not here")
def test_noise_is_rayshades_own(tmp_path):
    """Rayshade's noise.c and textaux.c, compiled as they are, at 200 points."""
    main = tmp_path / "main.c"
    main.write_text(r"""
#include <stdio.h>
#include <stdlib.h>
#include "common.h"
extern void NoiseInit(); extern Float Noise3(); extern void DNoise3(); extern Float fBm();
extern Float Chaos(), Marble();
double RSabstmp; void RLerror() {}
void *Malloc(unsigned n) { return malloc(n); } void *Calloc(unsigned n, unsigned s) { return calloc(n, s); }
int main() { double x, y, z; NoiseInit();
  while (scanf("%lf %lf %lf", &x, &y, &z) == 3) { Vector p = {x, y, z}, d; DNoise3(&p, &d);
    printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", Noise3(&p), d.x, d.y, d.z,
           fBm(&p, 0.5, 2.0, 4), Chaos(&p, 6), Marble(&p)); } return 0; }
""")
    program = tmp_path / "noise"
    subprocess.run(["gcc", "-w", f"-I{RAYSHADE_SOURCE}", "-o", str(program), str(main),
                    os.path.join(RAYSHADE_SOURCE, "noise.c"),
                    os.path.join(RAYSHADE_SOURCE, "textaux.c"), "-lm"], check=True)
    points = np.random.default_rng(7).uniform(-50, 50, (200, 3))
    answer = subprocess.run([str(program)], input="\n".join(" ".join(f"{v:.17g}" for v in p)
                                                            for p in points),
                            capture_output=True, text=True, check=True).stdout
    theirs = np.array([[float(v) for v in line.split()] for line in answer.splitlines()])
    np.testing.assert_allclose(noise.noise3(points), theirs[:, 0], atol=1e-12)
    np.testing.assert_allclose(noise.dnoise3(points), theirs[:, 1:4], atol=1e-12)
    np.testing.assert_allclose(noise.fbm(points, 0.5, 2.0, 4), theirs[:, 4], atol=1e-12)
    np.testing.assert_allclose(noise.chaos(points, 6), theirs[:, 5], atol=1e-12)
    np.testing.assert_allclose(marble_value(points), theirs[:, 6], atol=1e-12)


def test_checker_cells():
    # whole parts, each 1 - p where p <= 0, summed: 0 even; 1 odd; 1 + 1 + 1 odd; 2 + 0 + 1
    points = np.array([[0.5, 0.5, 0.5], [-0.5, 0.2, 0.3], [0.0, 0.0, 0.0], [2.5, 0.5, -0.25],
                       [1.0, 1.0, 0.5]])
    assert checker_odd(points).tolist() == [False, True, True, True, False]


def test_marble_wood_and_fbm_from_their_formulae():
    points = np.random.default_rng(3).uniform(-3, 3, (50, 3))
    c6 = noise.chaos(points, 6)
    np.testing.assert_allclose(marble_value(points),
                               ((np.sin(8 * c6 + 7 * points[:, 2]) + 1) / 2) ** 0.77)
    c7 = noise.chaos(points, 7)
    t = np.abs(np.sin(np.sin(8 * c7 + 7 * points[:, 0] + 3 * points[:, 1])))
    perturb = np.abs(np.sin(40 * c7 + 50 * points[:, 2]))
    brown = ((t + 1) / 2) ** 0.6 * (0.6 * perturb + 0.3)
    green = ((t + 1) / 2) ** 0.6 * (0.2 * perturb + 0.8)
    g = 0.5 * t ** 0.3
    expected = np.stack([(0.5 * brown + 0.35 * green) * 2 * g,
                         g * np.maximum(brown, green) * (0.15 * perturb + 0.85),
                         (0.25 * brown + 0.35 * green) * 2 * g], axis=-1)
    np.testing.assert_allclose(wood_colour(points), expected)
    fbm = SolidTexture("fbm", values=(0.2, 0.7, 0.5, 2.0, 4, 0.1))
    omega = 2.0 ** -1.0   # lambda^-(1 + 2h)/2 with h 0.5
    raw = noise.fbm(points, omega, 2.0, 4)
    np.testing.assert_allclose(fbm_value(fbm, points),
                               np.where(raw < 0.1, 0.2, 0.2 + 0.7 * (raw - 0.1)))


def test_colour_maps_take_the_entry_of_int_255_value():
    colours = np.linspace(0, 1, 256)[:, None] * [1.0, 0.5, 0.0]
    texture = SolidTexture("marble", colormap=colours)
    np.testing.assert_allclose(mapped(texture, np.array([0.0, 0.5, 0.999, 1.3, -0.2])),
                               colours[[0, 127, 254, 255, 0]])
    plain = SolidTexture("marble")
    np.testing.assert_allclose(mapped(plain, np.array([0.25])), [[0.25, 0.25, 0.25]])


def test_textures_apply_in_order_each_in_its_own_space():
    """A checker (cells of 2, moved by 1 in x) then a marble: odd cells take the checker's
    surface, and the marble scales whichever surface is there by its value at its own point."""
    red = Material(diffuse=(1, 0, 0))
    to_checker = np.diag([0.5, 0.5, 0.5, 1.0])
    to_checker[0, 3] = -0.5   # (p - 1) / 2: the inverse of translate 1 0 0, then scale 2
    to_marble = np.eye(4)
    to_marble[2, 3] = 3.0
    material = Material(textures=(SolidTexture("checker", to_checker, surface=red),
                                  SolidTexture("marble", to_marble)))
    points = np.array([[0.5, 0.5, 0.5], [1.5, 0.5, 0.5], [4.0, -1.0, 2.5]])
    normals = np.tile([0.0, 0.0, 1.0], (3, 1))
    result = textured(material, points, normals)
    at_checker = (points - [1, 0, 0]) / 2
    assert result.surface.tolist() == [int(v) for v in checker_odd(at_checker)]
    assert result.surface.tolist() == [1, 0, 1]   # (-0.25: 1 + 0 + 0), (0.25: 0), (1.5: 1+1+1)
    np.testing.assert_allclose(texture_points(material.textures[1], points),
                               points + [0, 0, 3])
    diffuse = np.where(result.surface[:, None] == 1, red.diffuse, material.diffuse)
    np.testing.assert_allclose(result.at.diffuse,
                               diffuse * marble_value(points + [0, 0, 3])[:, None])
    np.testing.assert_allclose(result.normal, normals)


def test_bump_adds_scaled_dnoise_to_the_normal():
    points = np.array([[0.3, 1.2, -0.7]])
    bump = Material(textures=(SolidTexture("bump", values=(0.4,)),))
    normal = np.array([[0.0, 0.0, 1.0]])
    expected = normal + 0.4 * noise.dnoise3(points)
    np.testing.assert_allclose(textured(bump, points, normal).normal,
                               expected / np.linalg.norm(expected))
    assert math.isclose(np.linalg.norm(textured(bump, points, normal).normal), 1.0)


def test_blotch_blends_its_surface_by_noise_above_mix():
    """SurfaceBlend(surf, blotch, 1 - v, v), v = (Noise3 - mix) / (1 - mix) above mix: at a
    lattice point Noise3 is R[m]/2, so the weight is worked out from the table."""
    hashes, randoms = noise.noise_tables()
    points = np.array([[float(x), 0.0, 0.0] for x in range(12)])
    ix = (points[:, 0].astype(int) + 1000000) & 0xFFF
    iy = iz = 1000000 & 0xFFF
    halves = randoms[hashes[hashes[hashes[ix] ^ iy] ^ iz] & 0xFF] / 2
    red = Material(ambient=(0.3, 0, 0), diffuse=(1, 0, 0), specular=(0, 0, 0), specpow=40)
    own = Material(ambient=(0, 0, 0.1), diffuse=(0, 0, 0.5), specular=(1, 1, 1), specpow=10)
    mix = 0.1
    weight = np.where(halves > mix, (halves - mix) / (1 - mix), 0.0)
    assert 0 < (weight > 0).sum() < len(points)   # some points each side of mix
    result = textured(Material(own.ambient, own.diffuse, own.specular, own.specpow, textures=(
        SolidTexture("blotch", values=(mix,), surface=red),)), points, np.zeros(points.shape))
    w = weight[:, None]
    np.testing.assert_allclose(result.at.diffuse, (1 - w) * [0, 0, 0.5] + w * [1, 0, 0])
    np.testing.assert_allclose(result.at.specpow, (1 - weight) * 10 + weight * 40)


def test_sky_maps_fbm_between_its_thresholds():
    """sky.c: It = ((maxval + fBm) / (2 maxval) - lthresh) / (cthresh - lthresh), clamped,
    to the power scale, maxval = 1 / (1 - omega); transp 1 - It, ambient and diffuse x It."""
    points = np.random.default_rng(5).uniform(-3, 3, (40, 3))
    sky = SolidTexture("sky", values=(2.0, 0.5, 2.0, 3, 0.6, 0.4))
    omega = 0.5   # 2^-(1 + 2 x 0.5)/2
    maxval = 1 / (1 - omega)
    raw = noise.noise3(points) + 0.5 * noise.noise3(2 * points) + 0.25 * noise.noise3(4 * points)
    value = np.clip(((maxval + raw) / (2 * maxval) - 0.4) / 0.2, 0, 1) ** 2
    np.testing.assert_allclose(sky_value(sky, points), value)
    result = textured(Material(textures=(sky,)), points, np.zeros(points.shape))
    np.testing.assert_allclose(result.at.transp, 1 - value)
    np.testing.assert_allclose(result.at.ambient, 0.1 * value[:, None] * [1, 1, 1])


def test_clouds_limb_term():
    """cloud.c: from (0, 0, 3) (distance 3 from the unit sphere's centre), a ray aimed at the
    centre has limb 1: transp 1 - (It - cthresh) / transcale; one along the sphere's limb
    (at angle asin(1/3) off the centre) limb 0: 1 - (It - lthresh) / transcale; a ray from
    inside the sphere sees it clear (transp 1, no ambient or diffuse)."""
    cloud = SolidTexture("cloud", values=(0.5, 0.5, 2.0, 2, 0.4, 0.6, 0.5))
    points = np.array([[0.2, 0.3, 0.1], [0.5, 0.1, 0.7]])
    raw = noise.noise3(points) + 0.5 * noise.noise3(2 * points)
    maxval = 1 / (1 - 2.0)   # 1 / (1 - beta), beta = 1 + 2h
    it = np.clip((maxval + raw) / (2 * maxval), 0, 1)
    origins = np.array([[0.0, 0.0, 3.0]] * 2)
    angle = math.asin(1 / 3)
    directions = np.array([[0, 0, -1.0], [math.sin(angle), 0, -math.cos(angle)]])
    transp, value = cloud_value(cloud, points, origins, directions)
    np.testing.assert_allclose(value, it)
    np.testing.assert_allclose(transp, np.clip(1 - (it - [0.4, 0.6]) / 0.5, 0, 1))
    inside, _ = cloud_value(cloud, points, origins * 0.3, directions)
    np.testing.assert_allclose(inside, 1.0)
    seen = textured(Material(textures=(cloud,)), points, np.zeros(points.shape),
                    origins=origins * 0.3)
    assert np.all(seen.at.ambient == 0) and np.all(seen.at.diffuse == 0)


def test_windy_is_wind_scaled_octaves_of_dnoise():
    """textaux.c's Windy with cscale 0 (a field of 1), bscale 0.5, two octaves of tscale 2,
    hscale 0.5, offset 0.25: (0.5 D(p) + D(2p) + 0.5 D(4p)) x 1.25; with cscale 2 the field is
    2 Chaos(wscale p, 7)."""
    points = np.random.default_rng(9).uniform(-2, 2, (30, 3))
    d = noise.dnoise3
    calm = SolidTexture("windy", values=(1.0, 0.3, 0.0, 0.5, 2, 2.0, 0.5, 0.25))
    np.testing.assert_allclose(windy_bump(calm, points),
                               (0.5 * d(points) + d(2 * points) + 0.5 * d(4 * points)) * 1.25)
    windy = SolidTexture("windy", values=(1.0, 0.3, 2.0, 0.5, 1, 2.0, 0.5, 0.25))
    field = 2 * noise.chaos(0.3 * points, 7)
    np.testing.assert_allclose(windy_bump(windy, points),
                               (0.5 * d(points) + field[:, None] * d(2 * points))
                               * (field + 0.25)[:, None])


def test_mount_takes_the_entry_at_its_noisy_height():
    """mount.c: entry int(256 (z + turb Chaos(p, 7) - slope (1 - n_z))), clamped; it scales
    the ambient, diffuse and specular colours."""
    colours = np.linspace(0, 1, 256)[:, None] * [1.0, 0.5, 0.25]
    mount = SolidTexture("mount", values=(0.0, 0.5), colormap=colours)
    points = np.array([[0, 0, 0.25], [0, 0, 0.25], [0, 0, -0.3], [0, 0, 2.0], [0, 0, 0.1]])
    normals = np.array([[0, 0, 1], [1, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, -1.0]])
    # 256 x 0.25 = 64; less 0.5 x 1 = 0.5 of height: 64 - 128 < 0; clamped; 2 x 256; 25.6 - 256
    assert mount_index(mount, points, normals).tolist() == [64, 0, 0, 255, 0]
    bumpy = SolidTexture("mount", values=(0.4, 0.0), colormap=colours)
    at = np.array([[0.3, 0.2, 0.5]])
    height = 0.5 + 0.4 * noise.chaos(at, 7)[0]
    assert mount_index(bumpy, at, normals[:1])[0] == int(height * 256)
    result = textured(Material(specular=(0.5, 0.5, 0.5), textures=(mount,)), points, normals)
    np.testing.assert_allclose(result.at.specular[0], 0.5 * colours[64])


def test_gloss_moves_the_normal_by_the_samples_point():
    """gloss.c: n + (1 - glossiness)(x u + y v), u = (-n_y, n_x, 0) unit (for n along z,
    (n_z, 0, -n_x)), v = n x u; made unit."""
    gloss = SolidTexture("gloss", values=(0.8,))
    up = np.array([[0.0, 0.0, 1.0]])
    # u = (1, 0, 0), v = z x u = (0, 1, 0): n + 0.2 (0.5, -1, 0)
    expected = np.array([0.1, -0.2, 1.0]) / np.linalg.norm([0.1, -0.2, 1.0])
    np.testing.assert_allclose(glossed(gloss, up, (0.5, -1.0))[0], expected)
    side = np.array([[1.0, 0.0, 0.0]])   # u = (0, 1, 0), v = x x y = z
    np.testing.assert_allclose(glossed(gloss, side, (1.0, 1.0))[0],
                               np.array([1, 0.2, 0.2]) / np.linalg.norm([1, 0.2, 0.2]))
    np.testing.assert_allclose(glossed(gloss, up, (0.0, 0.0)), up)   # one unjittered sample
