"""Rayshade's atmospheres against Rayshade 4.0's own pictures (tests/rayshade/*.png, ray -S 1
-j; fogdeck.png from one whose fogdeck.c calls fabs(), see the scene) of scenes in the style
of its documentation: a floor, spheres and boxes in fog, in mist, under a fog deck,
and fog with mist over a mirror and glass (every ray in air fogged over its own length)."""

from __future__ import annotations

import numpy as np
import pytest
from reference import traced_like_rayshade


@pytest.mark.parametrize("name", ["fog", "mist", "fogdeck", "fog_glass"])
def test_atmospheres_match_rayshades_pictures(renderer, name):
    traced, rayshade = traced_like_rayshade(renderer, name)
    difference = np.abs(traced - rayshade).max(axis=-1)
    assert (difference > 8).mean() < 0.02, f"{(difference > 8).sum()} pixels"
    assert np.percentile(difference, 99) <= 2
