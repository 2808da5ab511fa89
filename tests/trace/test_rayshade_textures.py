"""Rayshade's solid textures against Rayshade 4.0's own pictures (tests/rayshade/*.png, ray -S 1
-j) of scenes in the style of its texture examples: one texture a scene, on a plane, a sphere
and a box, each texture with transforms of its own (stripe: with each of Rayshade's mappings,
on a cylinder, disc, cone, torus and poly too)."""

from __future__ import annotations

import numpy as np
import pytest
from reference import traced_like_rayshade


@pytest.mark.parametrize("name", ["checker", "marble", "wood", "fbm", "bump", "stripe",
                                  "stripe_axes", "blotch", "cloud", "sky", "windy", "mount"])
def test_textured_scenes_match_rayshades_pictures(renderer, name):
    traced, rayshade = traced_like_rayshade(renderer, name)
    difference = np.abs(traced - rayshade).max(axis=-1)
    # (the pixels off are on silhouettes and shadows' edges, where a pixel's one ray meets
    # the other object in one picture and not the other)
    assert (difference > 8).mean() < 0.002, f"{(difference > 8).sum()} pixels"
    assert np.percentile(difference, 99) <= (1 if name in ("checker",) else 2)
