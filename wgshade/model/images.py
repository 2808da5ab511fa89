"""Rayshade's image textures in numpy (imagetext.c, image.c's ImageIndex, textaux.c's
TileValue): the reference the tests trust; its twin is wgsl/model/images.wgsl."""

from __future__ import annotations

import numpy as np

from wgshade.scene.textures import SolidTexture, TextureImage

OFF = 0.001   # TileValue's nearness to 0


def tiled_out(tileu: float, tilev: float, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """TileValue: where the image is not applied. Both 0: it repeats everywhere. A positive
    tile count n keeps it to 0..n in its direction, a negative one -n keeps it out of 0..n;
    both negative: out of the rectangle 0..-tileu by 0..-tilev only."""
    u_zero, v_zero = abs(tileu) < OFF, abs(tilev) < OFF
    if u_zero and v_zero:
        return np.zeros(np.shape(u), bool)
    out = np.zeros(np.shape(u), bool)
    if tileu > OFF:
        out |= (u > tileu) | (u < 0.0)
    if tilev > OFF:
        out |= (v > tilev) | (v < 0.0)
    if tileu < -OFF:
        out |= (u < -tileu) & (u > 0.0)
    if tilev < -OFF:
        out |= (v < -tilev) & (v > 0.0)
    if tileu < -OFF and tilev < -OFF:
        outside = (u > -tileu) | (u < 0.0) | (v > -tilev) | (v < 0.0)
        out &= ~outside
    return out


def pixel_at(u: np.ndarray, v: np.ndarray, width: int, height: int
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The pixel (ix, iy) that (u, v), taken into the unit square, falls in, and where in it
    (fx, fy, 0 to 1)."""
    fx = (u - np.floor(u)) * width
    fy = (v - np.floor(v)) * height
    ix = np.minimum(np.trunc(fx), width - 1).astype(np.int64)
    iy = np.minimum(np.trunc(fy), height - 1).astype(np.int64)
    return ix, iy, fx - ix, fy - iy


def image_index(image: TextureImage, ix: np.ndarray, iy: np.ndarray, fx: np.ndarray,
                fy: np.ndarray, smooth: bool) -> tuple[np.ndarray, np.ndarray]:
    """ImageIndex: the colours (..., 3: one channel repeated) and alpha (1 without) of pixel
    (ix, iy), or smooth, blended bilinearly by (fx, fy) with the pixels after it (the last
    column and row with the first)."""
    planes = image.colours.astype(np.float64) / 255.0
    if image.alpha is not None:
        planes = np.concatenate([planes, image.alpha[..., None] / 255.0], axis=-1)
    if not smooth:
        values = planes[iy, ix]
    else:
        height, width = image.colours.shape[:2]
        right, up = (ix + 1) % width, (iy + 1) % height
        wx, wy = fx[..., None], fy[..., None]
        values = ((1.0 - wx) * (1.0 - wy) * planes[iy, ix] + wx * (1.0 - wy) * planes[iy, right]
                  + (1.0 - wx) * wy * planes[up, ix] + wx * wy * planes[up, right])
    colours = values[..., :image.channels]
    if image.channels == 1:
        colours = np.repeat(colours, 3, axis=-1)
    alpha = values[..., -1] if image.alpha is not None else np.ones(values.shape[:-1])
    return colours, alpha


def image_values(texture: SolidTexture, u: np.ndarray, v: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The image texture at (u, v): (applied, colours (..., 3), alpha, slopes (..., 2)), where
    `applied` is false where TileValue leaves the image out or its alpha is below 0.001, the
    colours are taken into lo..hi but for the colour component, and the slopes are bump's:
    fu, fv, the first channel's rise to the next pixel along u and along v, into the range."""
    image = texture.image
    assert image is not None
    height, width = image.colours.shape[:2]
    smooth = texture.value("smooth") != 0.0
    ix, iy, fx, fy = pixel_at(u, v, width, height)
    colours, alpha = image_index(image, ix, iy, fx, fy, smooth)
    applied = ~tiled_out(texture.value("tileu"), texture.value("tilev"), u, v)
    if image.alpha is not None:
        applied &= alpha >= 0.001
    low, high = texture.value("lo"), texture.value("hi")
    slopes = np.zeros(np.shape(u) + (2,))
    if texture.component == "bump":
        next_u, _ = image_index(image, (ix + 1) % width, iy, fx, fy, smooth)
        next_v, _ = image_index(image, ix, (iy + 1) % height, fx, fy, smooth)
        # (Rayshade takes the difference into the range: lo + d (hi - lo))
        slopes = low + np.stack([next_u[..., 0] - colours[..., 0],
                                 next_v[..., 0] - colours[..., 0]], axis=-1) * (high - low)
    elif texture.component != "colour":
        colours = low + colours * (high - low)
    return applied, colours, alpha, slopes
