"""Calibrated cameras from files: intrinsics and a pose, as calibration tools write them."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError


def load_camera(path: str) -> Camera:
    """A pinhole Camera from a JSON file:

        {"width": 640, "height": 480, "fx": 500, "fy": 500, "cx": 319.5, "cy": 239.5,
         "camera_to_world": [[...], [...], [...], [0, 0, 0, 1]], "convention": "opencv"}

    `K` (3x3) may stand for fx, fy, cx, cy; `world_to_camera` for camera_to_world;
    `convention` is "opencv" (x right, y down, z forward; the default) or "opengl"."""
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
    poses = [kind for kind in ("camera_to_world", "world_to_camera") if kind in data]
    if len(poses) != 1:
        raise InputError(f"{path}: give exactly one of camera_to_world and world_to_camera")
    try:
        if "K" in data:
            matrix = np.asarray(data["K"], np.float64)
            if matrix.shape != (3, 3):
                raise InputError(f"K must be a 3x3 matrix, got shape {matrix.shape}")
            fx, fy, cx, cy = matrix[0, 0], matrix[1, 1], matrix[0, 2], matrix[1, 2]
        else:
            fx, fy, cx, cy = (float(data[key]) for key in ("fx", "fy", "cx", "cy"))
        width, height = data["width"], data["height"]
        return Camera.from_intrinsics(float(fx), float(fy), float(cx), float(cy), width,
                                      height, np.asarray(data[poses[0]], np.float64),
                                      poses[0], str(data.get("convention", "opencv")))
    except KeyError as error:
        raise InputError(f"{path}: missing {error.args[0]!r}") from None
    except (TypeError, ValueError) as error:
        raise InputError(f"{path}: {error}") from None
