"""Bad input and doubtful scenes: the errors and warnings, and the checks shared by the scene's parts."""

from __future__ import annotations

import numpy as np

RGB = tuple[float, float, float]
Vec3 = tuple[float, float, float]


class InputError(ValueError):
    """Bad input from the user: reported in one line, exit code 2."""


class SceneWarning(UserWarning):
    """A scene that renders, but likely not as meant (no light, a colour above 1, ...)."""

# Coordinates are 32-bit on the device: beyond this a squared distance would overflow.
MAX_COORDINATE = 1e18


def _vec3(value: object, what: str) -> Vec3:
    array = np.asarray(value, dtype=np.float64).reshape(-1)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise InputError(f"{what} must be three finite numbers, got {value!r}")
    if np.abs(array).max() > MAX_COORDINATE:
        raise InputError(f"{what} {tuple(array)} is too large (at most {MAX_COORDINATE:g})")
    return (float(array[0]), float(array[1]), float(array[2]))


MAX_IMAGE_SIDE = 32768
# The picture is returned as one (H, W, 4) uint8 array: at most 1 GiB of it.
MAX_IMAGE_PIXELS = 16384 * 16384


def check_size(width: int, height: int) -> None:
    if not (isinstance(width, (int, np.integer)) and isinstance(height, (int, np.integer))):
        raise InputError(f"image size must be whole numbers, got {width}x{height}")
    if width < 1 or height < 1:
        raise InputError(f"image size must be at least 1x1, got {width}x{height}")
    if width > MAX_IMAGE_SIDE or height > MAX_IMAGE_SIDE or width * height > MAX_IMAGE_PIXELS:
        raise InputError(f"image size {width}x{height} is too large (at most "
                         f"{MAX_IMAGE_SIDE} pixels a side and {MAX_IMAGE_PIXELS} in all)")
