"""Rayshade's solid textures against Rayshade 4.0's own pictures (tests/rayshade/*.png, ray -S 1
-j) of scenes in the style of its texture examples: one texture a scene, on a plane, a sphere
and a box, each texture with transforms of its own (stripe: with each of Rayshade's mappings,
on a cylinder, disc, cone, torus and poly too; image: its images in Rayshade's raw format,
which wgshade reads as it reads their PNGs)."""

from __future__ import annotations

import numpy as np
import pytest
from reference import traced_like_rayshade


@pytest.mark.parametrize("name", ["checker", "marble", "wood", "fbm", "bump", "stripe",
                                  "stripe_axes", "blotch", "cloud", "sky", "windy", "mount",
                                  "image", "image_components", "triangle_uv"])
def test_textured_scenes_match_rayshades_pictures(renderer, name):
    traced, rayshade = traced_like_rayshade(renderer, name)
    difference = np.abs(traced - rayshade).max(axis=-1)
    # (the pixels off are on silhouettes and shadows' edges, where a pixel's one ray meets
    # the other object in one picture and not the other)
    assert (difference > 8).mean() < 0.002, f"{(difference > 8).sum()} pixels"
    assert np.percentile(difference, 99) <= (1 if name in ("checker",) else 2)


@pytest.mark.parametrize("name", ["image", "image_components"])
def test_images_read_raw_and_as_png_draw_alike(renderer, name, tmp_path):
    """Each scene again with its images' PNGs (the raw files' rows, top row last)."""
    import os
    import shutil

    from reference import RAYSHADE

    text = open(os.path.join(RAYSHADE, f"{name}.ray")).read()
    for image in ("tiles", "rings"):
        shutil.copy(os.path.join(RAYSHADE, f"{image}.png"), tmp_path)
        text = text.replace(f"{image}.img", f"{image}.png")
    (tmp_path / f"{name}.ray").write_text(text)
    shutil.copy(os.path.join(RAYSHADE, f"{name}.png"), tmp_path)
    raw, _ = traced_like_rayshade(renderer, name)
    png, _ = traced_like_rayshade(renderer, name, folder=str(tmp_path))
    assert np.array_equal(raw, png)
