"""Outputs beyond colour: what the attribute pass leaves per pixel, and the arrays made of it.

The attribute pass (wgsl/raster/attributes.wgsl) draws the scene's triangles once more into depth,
object and face indices and shaded normals, only when such outputs are asked for; depth is
turned into distances and points here, in float64, on the host.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError

OUTPUTS: tuple[str, ...] = ("colour", "depth", "normal", "object", "face", "position")
# Bytes per pixel of each attribute target, as read back.
TARGET_BYTES: dict[str, int] = {"depth": 4, "ids": 8, "normal": 16}
# The most any one buffer of a kind's holds per pixel, which bounds its tiles: deferred Phong
# records ids and depth in one buffer.
KIND_BYTES: dict[str, int] = {"depth": 4, "ids": 12, "surface": 16}
# WebGPU copies textures to buffers in rows of a multiple of this many bytes.
COPY_ROW_ALIGNMENT = 256


def checked_outputs(outputs: Iterable[str] | str, mode: str) -> tuple[str, ...]:
    """The outputs asked for, in OUTPUTS' order, refused where unknown or where the mode
    draws no surface (the wire frame draws lines, which have no normal, and leaves its hidden
    surfaces undrawn)."""
    asked = (outputs,) if isinstance(outputs, str) else tuple(outputs)
    unknown = [name for name in asked if name not in OUTPUTS]
    if unknown:
        raise InputError(f"unknown output {unknown[0]!r}; choose from {', '.join(OUTPUTS)}")
    if not asked:
        raise InputError(f"no output asked for; choose from {', '.join(OUTPUTS)}")
    if mode == "wireframe" and set(asked) - {"colour"}:
        raise InputError("the wire frame draws lines, not surfaces: depth, normal, object, "
                         "face and position outputs need flat, gouraud or phong")
    return tuple(name for name in OUTPUTS if name in asked)


def attribute_targets(outputs: tuple[str, ...]) -> str | None:
    """What the attribute pass draws for these outputs: "surface" (indices and normals),
    "ids" (indices), "depth" (depth alone) or None (no attribute pass)."""
    if "normal" in outputs:
        return "surface"
    if "object" in outputs or "face" in outputs:
        return "ids"
    if "depth" in outputs or "position" in outputs:
        return "depth"
    return None


def target_names(targets: str) -> tuple[str, ...]:
    return {"depth": ("depth",), "ids": ("depth", "ids"),
            "surface": ("depth", "ids", "normal")}[targets]


def bytes_per_row(width: int, target: str) -> int:
    row = width * TARGET_BYTES[target]
    return -(-row // COPY_ROW_ALIGNMENT) * COPY_ROW_ALIGNMENT


def linear_depth(depth_values: np.ndarray, camera: Camera, near: float, far: float,
                 out: np.ndarray) -> None:
    """Distance along the view axis from the eye's plane into `out` (float32), +inf where
    nothing was drawn, from the depth buffer's reversed values (see Camera.view_projection);
    `out` may be `depth_values` itself."""
    if camera.orthographic:
        undrawn = depth_values <= 0.0
        np.multiply(depth_values, np.float32(near - far), out=out)
        out += np.float32(far)
        out[undrawn] = np.inf
    else:
        with np.errstate(divide="ignore"):   # background, 0: near / 0 is +inf
            np.divide(np.float32(near), depth_values, out=out)


def points_at_depth(camera: Camera, depth: np.ndarray) -> np.ndarray:
    """World points (H, W, 3, float64) under each pixel's centre at its distance `depth`
    along the view axis; NaN where the depth is infinite (background)."""
    right, up, forward = camera.basis()
    across, above = camera.pixel_offsets()
    drawn = np.isfinite(depth)
    distance = np.where(drawn, depth, np.nan).astype(np.float64)
    points = np.empty(depth.shape + (3,))
    for axis in range(3):   # a plane at a time: (H, W) temporaries, not (H, W, 3) ones
        sideways = across[None, :] * right[axis] + above[:, None] * up[axis]
        if camera.orthographic:
            points[..., axis] = camera.eye[axis] + sideways + distance * forward[axis]
        else:
            points[..., axis] = camera.eye[axis] + distance * (forward[axis] + sideways)
    return points


def frame_outputs(outputs: tuple[str, ...], colour: np.ndarray | None,
                  attributes: dict[str, np.ndarray], camera: Camera) -> dict[str, np.ndarray]:
    """The arrays asked for, by name, from the colour picture and the attribute targets
    (depth already linear)."""
    result: dict[str, np.ndarray] = {}
    depth = attributes.get("depth")
    for name in outputs:
        if name == "colour":
            assert colour is not None
            result[name] = colour
        elif name == "depth":
            result[name] = depth
        elif name == "position":
            assert depth is not None
            result[name] = points_at_depth(camera, depth)
        elif name in ("object", "face"):   # views of the one (H, W, 2) array read back
            result[name] = attributes["ids"][..., 0 if name == "object" else 1]
        elif name == "normal":
            result[name] = attributes["normal"][..., :3]
    return result
