"""The numpy reference itself, against the formulas of the notes written out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from wgshade.model.illumination import (
    POWER_TABLE_SIZE,
    attenuation,
    cos_power,
    illuminate,
    normalise_intensity,
)
from wgshade.scene.lights import ATTENUATION_PRESETS, Light
from wgshade.scene.materials import Material


@pytest.mark.parametrize("name,formula", [
    ("inverse-square", lambda d: np.minimum(1.0 / d**2, 1.0)),
    ("soft", lambda d: np.minimum(1.0 / (0.25 + 0.25 * d + 0.5 * d**2), 1.0)),
    ("inverse", lambda d: np.minimum(1.0 / d, 1.0)),
])
def test_attenuation_presets_are_the_notes_curves(name, formula):
    distances = np.linspace(0.05, 20.0, 200)
    np.testing.assert_allclose(attenuation(distances, ATTENUATION_PRESETS[name]),
                               formula(distances))


def test_attenuation_is_defined_at_zero_distance_and_zero_coefficients():
    assert attenuation(np.array(0.0), (0.0, 0.0, 1.0)) == 1.0
    assert attenuation(np.array(3.0), (0.0, 0.0, 0.0)) == 1.0


@pytest.mark.parametrize("n", [1.0, 2.0, 8.0, 64.0])
def test_the_cheap_power_matches_cos_n_at_the_ends(n):
    cosine = np.linspace(0.0, 1.0, 101)
    approx = cos_power(cosine, n, "approx")
    np.testing.assert_allclose(approx, cosine / (n - n * cosine + cosine), atol=1e-12)
    assert approx[-1] == 1.0 and approx[0] == 0.0
    exact = cos_power(cosine, n, "exact")
    assert np.all(np.diff(approx) >= 0)
    if n == 1.0:
        np.testing.assert_allclose(approx, exact)


@pytest.mark.parametrize("n", [1.0, 10.0, 100.0, 260.0])
def test_the_power_table_is_within_half_a_level_of_cos_n_and_its_bound(n):
    cosine = np.linspace(-0.2, 1.0, 200_001)
    tabled = cos_power(cosine, n, "table")
    error = np.abs(tabled - cos_power(cosine, n, "exact")).max()
    bound = n * (n - 1.0) / (8.0 * (POWER_TABLE_SIZE - 1) ** 2)
    assert error <= bound + 1e-7 and error < 0.5 / 255
    assert np.all(tabled[cosine <= 0.0] == 0.0)


def test_specular_is_zero_where_the_light_is_behind():
    material = Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(1, 1, 1), specpow=1)
    point = np.zeros((1, 3))
    normal = np.array([[0.0, 0.0, 1.0]])
    view = np.array([[0.0, 0.0, -1.0]])  # R.V > 0 for a light below the surface
    light = Light.directional((0.0, 0.0, -1.0))
    assert illuminate(point, normal, view, material, [light], (0, 0, 0)).max() == 0.0


def test_one_light_by_hand():
    material = Material(ambient=(0.1, 0.2, 0.3), diffuse=(0.5, 0.4, 0.3), specular=(0.2, 0.2, 0.2),
                        specpow=3.0)
    light = Light.point((0.0, 0.0, 2.0), (1.0, 0.5, 0.25), attenuation=(0.0, 1.0, 0.0))
    point = np.array([[1.0, 0.0, 0.0]])
    normal = np.array([[0.0, 0.0, 1.0]])
    view = np.array([[0.0, 0.0, 1.0]])
    to_light = np.array([-1.0, 0.0, 2.0]) / np.sqrt(5.0)
    n_dot_l = to_light[2]
    reflected = 2 * n_dot_l * np.array([0, 0, 1.0]) - to_light
    spec = reflected[2] ** 3
    fatt = 1.0 / np.sqrt(5.0)
    expected = (np.array([0.05, 0.1, 0.15]) + fatt * np.array([1.0, 0.5, 0.25])
                * (np.array([0.5, 0.4, 0.3]) * n_dot_l + 0.2 * spec))
    got = illuminate(point, normal, view, material, [light], (0.5, 0.5, 0.5))
    np.testing.assert_allclose(got[0], expected)


def test_max_normalisation_keeps_channel_ratios():
    intensity = np.array([[2.0, 1.0, 0.5], [0.5, 0.25, 0.1]])
    out = normalise_intensity(intensity, "max")
    np.testing.assert_allclose(out[0], [1.0, 0.5, 0.25])
    np.testing.assert_allclose(out[1], intensity[1])
