"""Framing a bare mesh: its vertices' projection, computed here with numpy from the camera's
eye, look point, up and angles, is centred and fills the picture but for the margin."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from wgshade.geometry.framing import MARGIN, VIEWS, framing_camera
from wgshade.scene.camera import Camera


def pinhole_pixels(camera: Camera, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (x right, y down) of `points` through a centred pinhole, and their
    depths along the view axis."""
    eye, look, up = (np.asarray(v, np.float64) for v in (camera.eye, camera.look, camera.up))
    forward = (look - eye) / np.linalg.norm(look - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    upward = np.cross(right, forward)
    relative = points - eye
    depth = relative @ forward
    x = relative @ right / depth / math.tan(math.radians(camera.fov) / 2.0)
    y = relative @ upward / depth / math.tan(math.radians(camera.vertical_fov) / 2.0)
    return np.stack([(x + 1.0) / 2.0 * camera.width, (1.0 - y) / 2.0 * camera.height], 1), depth


def sheared_rod() -> np.ndarray:
    """The issue's rod: 0.5 x 0.5 x 20 along z, its far end sheared 3 units along x."""
    vertices = np.asarray(trimesh.creation.box(extents=(0.5, 0.5, 20.0)).vertices, np.float64)
    vertices[:, 0] += 3.0 * (vertices[:, 2] + 10.0) / 20.0
    return vertices


def margins(camera: Camera, points: np.ndarray) -> tuple[float, float, float, float]:
    """Left, right, top and bottom room, in pixels, round the points' projection."""
    pixels, depth = pinhole_pixels(camera, points)
    assert np.all(depth > 0.0)
    low, high = pixels.min(axis=0), pixels.max(axis=0)
    return low[0], camera.width - high[0], low[1], camera.height - high[1]


def test_a_deep_sheared_rod_seen_from_the_front_is_centred_with_the_margin():
    rod = sheared_rod()
    camera = framing_camera(rod, 256, 256, view="front")
    left, right, top, bottom = margins(camera, rod)
    assert abs(left - right) < 1.0 and abs(top - bottom) < 1.0
    # the wider side of the projection fills the picture but for the margin
    room = 256.0 * (1.0 - 1.0 / MARGIN) / 2.0
    assert min(left, top) == pytest.approx(room, abs=1.0)


@pytest.mark.parametrize("view", list(VIEWS))
@pytest.mark.parametrize("size", [(256, 256), (400, 150), (120, 300)])
def test_every_view_centres_deep_meshes_in_any_picture(view, size):
    width, height = size
    rod = sheared_rod() @ np.array([[1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [0.0, -0.8, 0.6]])
    camera = framing_camera(rod + (40.0, -7.0, 3.0), width, height, view=view, up="z")
    left, right, top, bottom = margins(camera, rod + (40.0, -7.0, 3.0))
    assert abs(left - right) < 1e-6 * width and abs(top - bottom) < 1e-6 * height
    fills = (width - left - right) / width, (height - top - bottom) / height
    assert max(fills) == pytest.approx(1.0 / MARGIN, rel=1e-6)
    assert min(fills) <= 1.0 / MARGIN + 1e-9
    # the look point lies on the line of sight, at the depth of the mesh's middle
    eye, look = np.asarray(camera.eye), np.asarray(camera.look)
    middle = (rod.min(axis=0) + rod.max(axis=0)) / 2.0 + (40.0, -7.0, 3.0)
    forward = (look - eye) / np.linalg.norm(look - eye)
    assert (look - eye) @ forward == pytest.approx((middle - eye) @ forward)
