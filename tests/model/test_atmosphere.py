"""The numpy twins of Rayshade's atmospheric effects against values worked out by hand."""

from __future__ import annotations

import math

import numpy as np

from wgshade.model.atmosphere import apply_effect, atmospherics, exp_atten, pa_chaos
from wgshade.model.noise import noise3
from wgshade.scene.atmosphere import FAR_AWAY, Atmosphere, Fog, Fogdeck, Mist

UP = np.array([0.0, 0.0, 1.0])
ALONG = np.array([1.0, 0.0, 0.0])


def test_exp_atten_halves_per_trans_and_cuts_off():
    assert math.isclose(exp_atten(2.0, 2.0), 0.5, rel_tol=1e-8)   # (Rayshade's ln(1/2))
    assert math.isclose(exp_atten(6.0, 2.0), 0.125, rel_tol=1e-7)
    assert exp_atten(1.0, 0.0) == 0.0 and exp_atten(1.0, 1e-6) == 0.0   # trans < EPSILON
    assert exp_atten(14.5, 1.0) == 0.0   # ln(1/2) 14.5 < -10
    assert exp_atten(14.0, 1.0) > 0.0
    assert exp_atten(FAR_AWAY, 1e6) == 0.0


def test_fog_blends_each_channel_towards_its_colour():
    fog = Fog((1.0, 0.5, 0.0), (2.0, 4.0, 1e-9))
    colour = apply_effect(fog, np.array([0.2, 0.2, 0.2]), np.zeros(3), ALONG, 4.0)
    # atten 1/4, 1/2, 0
    assert np.allclose(colour, [0.25 * 0.2 + 0.75, 0.5 * 0.2 + 0.25, 0.0])
    sky = apply_effect(fog, np.array([0.2, 0.2, 0.2]), np.zeros(3), ALONG, FAR_AWAY)
    assert np.allclose(sky, fog.colour)


def test_mist_weights_distance_by_its_density_over_height():
    mist = Mist((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), zero=0.0, scale=1.0)
    # level at z = 0: density e^0 = 1, so distance 1 (its trans) leaves half
    level = apply_effect(mist, np.zeros(3), np.zeros(3), ALONG, 1.0)
    assert np.allclose(level, 0.5)
    # rising from z = 0 to z = 1 over distance 1: density (1 - 1/e) / 1
    risen = apply_effect(mist, np.zeros(3), np.zeros(3), UP, 1.0)
    assert np.allclose(risen, 1.0 - 2.0 ** -(1.0 - math.exp(-1.0)))
    # zero 1 and height 1 cancel: as level at 0
    high = Mist((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), zero=1.0, scale=1.0)
    assert np.allclose(apply_effect(high, np.zeros(3), UP, ALONG, 1.0), 0.5)
    # the sky straight up: density (e^0 - e^-1e14) / 1e14 over 1e14: as distance 1 level
    sky = apply_effect(mist, np.zeros(3), np.zeros(3), UP, FAR_AWAY)
    assert np.allclose(sky, 0.5)


def test_fogdeck_fogs_beyond_its_plane_by_its_noise():
    points = np.array([[0.3, 0.7, 0.0], [1.1, -0.4, 0.0]])
    expected = abs(noise3(points)) + 0.5 * abs(noise3(2.0 * points))
    assert np.allclose(pa_chaos(points, 2), expected)
    deck = Fogdeck(altitude=1.0, offset=0.5, scale=(1, 1, 1), chaos_scale=0.0, octaves=2,
                   colour=(1.0, 1.0, 1.0), trans=(1.0, 1.0, 1.0))
    start = np.array([0.0, 0.0, 0.0])
    # meets the plane at 1 up; 1 beyond it at trans 1 / 0.5: atten 2^-(1/2)
    assert np.allclose(apply_effect(deck, np.zeros(3), start, UP, 2.0), 1.0 - 2.0 ** -0.5)
    # not reaching the plane, level, or below it looking down: untouched
    assert np.allclose(apply_effect(deck, np.zeros(3), start, UP, 0.5), 0.0)
    assert np.allclose(apply_effect(deck, np.zeros(3), start, ALONG, 9.0), 0.0)
    assert np.allclose(apply_effect(deck, np.zeros(3), start, -UP, 9.0), 0.0)
    noisy = Fogdeck(1.0, 0.2, (2, 3, 1), 0.8, 3, (1.0, 1.0, 1.0), (1.0, 1.0, 1.0))
    way = np.array([0.6, 0.0, 0.8])
    at = 1.25 * way * np.array([2, 3, 1])
    density = 0.2 + 0.8 * pa_chaos(at, 3)
    assert np.allclose(apply_effect(noisy, np.zeros(3), start, way, 3.25),
                       1.0 - 2.0 ** -(2.0 * density))


def test_effects_apply_last_first():
    atmosphere = Atmosphere((Fog((1, 0, 0), (1, 1, 1)), Fog((0, 1, 0), (1, 1, 1))))
    colour = atmospherics(atmosphere, np.zeros(3), np.zeros(3), ALONG, 1.0)
    # green's fog first (half green), then red's: half of that and half red
    assert np.allclose(colour, [0.5, 0.25, 0.0])
