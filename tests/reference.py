"""An independent numpy ray caster: which face each pixel centre sees, where, with what weights.

The GPU rasterises; this casts one ray per pixel centre. Where both agree on the face (away
from silhouettes and face edges), the pixel's value follows from wgshade.model.illumination alone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from paths import RAYSHADE

from wgshade.scene.camera import Camera


@dataclass
class Hits:
    face: np.ndarray          # (H, W) face index, -1 where the ray misses
    weights: np.ndarray       # (H, W, 3) barycentric weights of the hit (perspective-correct)
    points: np.ndarray        # (H, W, 3) world-space hit points
    screen_weights: np.ndarray  # (H, W, 3) barycentric weights in screen space

    def interior(self, margin: int = 1) -> np.ndarray:
        """Pixels whose neighbours within `margin` all see the same face."""
        face = self.face
        keep = face >= 0
        padded = np.pad(face, margin, constant_values=-2)
        height, width = face.shape
        for dy in range(-margin, margin + 1):
            for dx in range(-margin, margin + 1):
                keep &= padded[margin + dy:margin + dy + height,
                               margin + dx:margin + dx + width] == face
        return keep

    def smooth_interior(self, margin: int = 1) -> np.ndarray:
        """Pixels whose neighbours within `margin` all see the mesh (away from silhouettes)."""
        hit = self.face >= 0
        padded = np.pad(hit, margin, constant_values=False)
        keep = hit.copy()
        height, width = hit.shape
        for dy in range(-margin, margin + 1):
            for dx in range(-margin, margin + 1):
                keep &= padded[margin + dy:margin + dy + height, margin + dx:margin + dx + width]
        return keep


def same_within(labels: np.ndarray, margin: int = 1) -> np.ndarray:
    """Pixels whose neighbours within `margin` all carry the same label."""
    keep = np.ones(labels.shape, bool)
    padded = np.pad(labels, margin, constant_values=-99)
    height, width = labels.shape
    for dy in range(-margin, margin + 1):
        for dx in range(-margin, margin + 1):
            keep &= padded[margin + dy:margin + dy + height, margin + dx:margin + dx + width] \
                == labels
    return keep


def smooth_pixels(picture: np.ndarray, levels: int) -> np.ndarray:
    """Pixels within `levels` of each of their neighbours in every channel: away from edges
    and steep shading, where a tessellation and an exact surface agree."""
    height, width = picture.shape[:2]
    padded = np.pad(picture.astype(int), ((1, 1), (1, 1), (0, 0)), mode="edge")
    change = np.zeros((height, width), int)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            change = np.maximum(change, np.abs(padded[1 + dy:1 + dy + height,
                                                      1 + dx:1 + dx + width]
                                               - picture.astype(int)).max(-1))
    return change <= levels


def _project(camera: Camera, points: np.ndarray) -> np.ndarray:
    """Pixel coordinates (x right, y down, pixel centres at +0.5) of world points, for
    centred cameras."""
    right, up, forward = camera.basis()
    offset = points - np.asarray(camera.eye)
    if camera.orthographic:
        half_x, half_y = camera.half_extent()
        ndc_x, ndc_y = (offset @ right) / half_x, (offset @ up) / half_y
    else:
        depth = offset @ forward
        tx = np.tan(np.radians(camera.fov) / 2.0)
        ty = np.tan(np.radians(camera.vertical_fov) / 2.0)
        ndc_x = (offset @ right) / (depth * tx)
        ndc_y = (offset @ up) / (depth * ty)
    return np.stack([(ndc_x + 1.0) / 2.0 * camera.width,
                     (1.0 - ndc_y) / 2.0 * camera.height], axis=-1)


def raycast(camera: Camera, vertices: np.ndarray, faces: np.ndarray,
            rays: tuple[np.ndarray, np.ndarray] | None = None) -> Hits:
    """The first face hit by each pixel's ray: the camera's own rays, or `rays` (origins and
    unit directions, (H, W, 3) each or broadcastable) worked out by the test."""
    origin, directions = camera.pixel_rays() if rays is None else rays
    height, width = camera.height, camera.width
    best_t = np.full((height, width), np.inf)
    face_of = np.full((height, width), -1)
    weights = np.zeros((height, width, 3))
    vertices = np.asarray(vertices, dtype=np.float64)
    for index, (a, b, c) in enumerate(vertices[faces]):
        edge1, edge2 = b - a, c - a
        p = np.cross(directions, edge2)
        det = p @ edge1
        with np.errstate(divide="ignore", invalid="ignore"):
            inverse = 1.0 / det
            s = origin - a
            u = np.sum(p * s, axis=-1) * inverse
            q = np.cross(s, edge1)
            v = np.sum(directions * q, axis=-1) * inverse
            t = (q @ edge2) * inverse
        hit = (np.abs(det) > 1e-12) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0) & (t < best_t)
        best_t = np.where(hit, t, best_t)
        face_of = np.where(hit, index, face_of)
        weights = np.where(hit[..., None], np.stack([1 - u - v, u, v], axis=-1), weights)
    # The hit points from the barycentric weights: on the face's plane to the last bit, so
    # that a light in that plane sees N.L = 0 exactly, as the device does.
    points = origin + directions * np.where(np.isfinite(best_t), best_t, 0.0)[..., None]
    hit_any = face_of >= 0
    corners_hit = vertices[faces[face_of[hit_any]]]
    points[hit_any] = np.einsum("nk,nkj->nj", weights[hit_any], corners_hit)

    pixel_x, pixel_y = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    screen = np.zeros((height, width, 3))
    projected = _project(camera, vertices)[faces]  # (F, 3, 2)
    covered = face_of >= 0
    corners = projected[face_of[covered]]
    a, b, c = corners[:, 0], corners[:, 1], corners[:, 2]
    point = np.stack([pixel_x[covered], pixel_y[covered]], axis=-1)

    def cross2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]

    area = cross2(b - a, c - a)
    wb = cross2(point - a, c - a) / area
    wc = cross2(b - a, point - a) / area
    screen[covered] = np.stack([1 - wb - wc, wb, wc], axis=-1)
    return Hits(face_of, weights, points, screen)


def traced_like_rayshade(renderer, name: str, edit=None, folder: str = RAYSHADE,
                         **load_options: object) -> tuple[np.ndarray, np.ndarray]:
    """The trace mode's picture of tests/rayshade/NAME.ray (changed by `edit(scene)` where
    given), sampled as Rayshade samples (pixel i at i - 0.5: the principal point moved a
    pixel), and Rayshade 4.0's own picture of it, NAME.png (ray -S 1 -j: one sample a pixel,
    no jitter), as ints; both from `folder`."""
    import os
    from dataclasses import replace

    import imageio.v3 as iio

    from wgshade.formats.rayfile import load_scene

    scene = load_scene(os.path.join(folder, f"{name}.ray"), mode="trace",
                       **load_options)  # type: ignore[arg-type]
    if edit is not None:
        scene = edit(scene)
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    traced = renderer.render(replace(scene, camera=camera), mode="trace")[..., :3]
    return traced.astype(int), iio.imread(os.path.join(folder, f"{name}.png")).astype(int)
