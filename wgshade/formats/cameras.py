"""Calibrated cameras from files: intrinsics and a pose, as calibration tools write them."""

from __future__ import annotations

import difflib
import json
import math
from typing import Any

import numpy as np

from wgshade.scene.camera import PROJECTIONS, Camera
from wgshade.scene.errors import InputError

INTRINSICS = ("fx", "fy", "cx", "cy")
POSES = ("camera_to_world", "world_to_camera")
KEYS = ("width", "height", *INTRINSICS, "K", *POSES, "convention", "projection",
        "view_height", "distortion")


def load_camera(path: str) -> Camera:
    """A Camera from a JSON file:

        {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5,
         "camera_to_world": [[...], [...], [...], [0, 0, 0, 1]], "convention": "opencv"}

    `K` (3x3, any multiple of one whose last row is 0 0 1, no skew) may stand for fx, fy,
    cx, cy; `world_to_camera` for camera_to_world; `convention` is "opencv" (x right, y
    down, z forward; the default) or "opengl". `projection` "orthographic" makes an affine
    camera: fx = fy (or K) in pixels per scene unit, or `view_height` (the picture's height
    in scene units; cx, cy then optional, by default the centre). `distortion`, if given,
    is all zeros: a pinhole draws no lens distortion. Any other key is refused."""
    try:
        with open(path, encoding="utf-8") as stream:
            data: Any = json.load(stream)
    except FileNotFoundError:
        raise InputError(f"{path}: no such camera file") from None
    except json.JSONDecodeError as error:
        raise InputError(f"{path}:{error.lineno}:{error.colno}: {error.msg}") from None
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read the camera file ({error})") from None
    if not isinstance(data, dict):
        raise InputError(f"{path}: a camera file holds one JSON object")
    try:
        return camera_from_dict(data)
    except InputError as error:
        raise InputError(f"{path}: {error}") from None


def camera_from_dict(data: dict[str, Any]) -> Camera:
    """The Camera a camera file's object describes (see load_camera)."""
    unknown = [key for key in data if key not in KEYS]
    if unknown:
        raise InputError("unknown " + ", ".join(_unknown(key) for key in unknown)
                         + f"; a camera file's keys are {', '.join(KEYS)}")
    poses = [kind for kind in POSES if kind in data]
    if len(poses) != 1:
        raise InputError("give exactly one of camera_to_world and world_to_camera")
    _check_distortion(data.get("distortion"))
    projection = data.get("projection", "perspective")
    if projection not in PROJECTIONS:
        raise InputError(f"unknown projection {projection!r}; choose one of "
                         f"{', '.join(PROJECTIONS)}")
    convention = data.get("convention", "opencv")
    if not isinstance(convention, str):
        raise InputError(f"convention must be a string, got {convention!r}")
    width, height = _whole(data, "width"), _whole(data, "height")
    if "view_height" in data:
        fx, fy, cx, cy = _scale_from_height(data, width, height, projection)
    else:
        fx, fy, cx, cy = _intrinsics(data)
    return Camera.from_intrinsics(fx, fy, cx, cy, width, height,
                                  _matrix(data, poses[0], (4, 4)), poses[0], convention,
                                  projection)


def _unknown(key: str) -> str:
    close = difflib.get_close_matches(key, KEYS, n=1)
    return f"key {key!r}" + (f" (did you mean {close[0]!r}?)" if close else "")


def _intrinsics(data: dict[str, Any]) -> tuple[float, float, float, float]:
    """fx, fy, cx, cy from K or the four keys, not both."""
    if "K" not in data:
        return (_number(data, "fx"), _number(data, "fy"), _number(data, "cx"),
                _number(data, "cy"))
    both = [key for key in INTRINSICS if key in data]
    if both:
        raise InputError(f"K and {', '.join(both)} both give the intrinsics: give one form")
    matrix = _matrix(data, "K", (3, 3))
    last = matrix[2]
    if last[2] == 0.0 or np.any(np.abs(last[:2]) > 1e-12 * abs(last[2])):
        raise InputError(f"K's last row must be 0 0 1 (or a multiple of it), got "
                         f"{' '.join(f'{v:g}' for v in last)}")
    matrix = matrix / last[2]   # a scaled K stands for the same camera
    fx, fy = matrix[0, 0], matrix[1, 1]
    tolerance = 1e-9 * max(abs(fx), abs(fy))
    if abs(matrix[0, 1]) > tolerance:
        raise InputError(f"K has a skew (K[0][1] = {matrix[0, 1]:g} where K[2][2] is 1): "
                         "the pinhole draws rectangular pixels only")
    if abs(matrix[1, 0]) > tolerance:
        raise InputError(f"K[1][0] must be 0, got {matrix[1, 0]:g} (where K[2][2] is 1)")
    return float(fx), float(fy), float(matrix[0, 2]), float(matrix[1, 2])


def _scale_from_height(data: dict[str, Any], width: int, height: int,
                       projection: str) -> tuple[float, float, float, float]:
    """An orthographic camera's fx = fy (pixels per unit) and principal point from its
    view_height and optional cx, cy."""
    if projection != "orthographic":
        raise InputError('view_height is for an orthographic camera (add "projection": '
                         '"orthographic")')
    both = [key for key in ("K", "fx", "fy") if key in data]
    if both:
        raise InputError(f"view_height and {', '.join(both)} both give the scale: give one")
    view_height = _number(data, "view_height")
    if view_height <= 0.0:
        raise InputError(f"view_height must be above 0, got {view_height:g}")
    given = [key for key in ("cx", "cy") if key in data]
    if len(given) == 1:
        raise InputError(f"give both cx and cy, or neither (the picture's centre), not "
                         f"{given[0]} alone")
    cx = _number(data, "cx") if given else (width - 1) / 2.0
    cy = _number(data, "cy") if given else (height - 1) / 2.0
    return height / view_height, height / view_height, cx, cy


def _check_distortion(coefficients: Any) -> None:
    if coefficients is None:
        return
    if not (isinstance(coefficients, list)
            and all(_is_number(value) for value in coefficients)):
        raise InputError(f"distortion must be a list of numbers, got {coefficients!r}")
    if any(value != 0 for value in coefficients):
        raise InputError(f"distortion {coefficients} is not drawn: the camera is a pinhole "
                         "without lens distortion (undistort the pictures, or give zeros)")


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def _number(data: dict[str, Any], key: str) -> float:
    if key not in data:
        raise InputError(f"missing {key!r}")
    if not _is_number(data[key]):
        raise InputError(f"{key} must be a finite number, got {data[key]!r}")
    return float(data[key])


def _whole(data: dict[str, Any], key: str) -> int:
    """A whole number, however written: 320 and 320.0 alike."""
    value = _number(data, key)
    if not value.is_integer():
        raise InputError(f"{key} must be a whole number, got {data[key]!r}")
    return int(value)


def _matrix(data: dict[str, Any], key: str, shape: tuple[int, int]) -> np.ndarray:
    value = data[key]
    rows = value if isinstance(value, list) and all(isinstance(r, list) for r in value) else []
    if not (len(rows) == shape[0] and all(len(row) == shape[1] for row in rows)
            and all(_is_number(v) for row in rows for v in row)):
        raise InputError(f"{key} must be a {shape[0]}x{shape[1]} matrix (a list of "
                         f"{shape[0]} rows) of finite numbers")
    return np.array(rows, np.float64)
