"""Rayshade's primitives met by rays in numpy, in double precision, from their definitions (the
implicit surface of each canonical shape, wgshade/scene/shapes.py): the nearest crossing on
each ray and the outward normal there. The torus's quartic is solved by numpy's roots, not by
the device's Ferrari."""

from __future__ import annotations

import numpy as np

from wgshade.scene.shapes import Shape


def _canonical(shape: Shape, origins: np.ndarray, directions: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    to_shape = shape.to_shape()
    o = origins @ to_shape[:3, :3].T + to_shape[:3, 3]
    return o, directions @ to_shape[:3, :3].T


def _quadratic(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """(N, 2): the real roots of a t^2 + 2 b t + c, smaller first, NaN where none."""
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(b * b - a * c)
        return np.sort(np.stack([(-b - root) / a, (-b + root) / a], axis=-1), axis=-1)


def _first(candidates: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """The smallest valid positive candidate of each row, inf where none."""
    with np.errstate(invalid="ignore"):
        ok = valid & (candidates > 0.0)
    return np.where(ok, candidates, np.inf).min(axis=-1)


def shape_distances(shape: Shape, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Each ray's distance (in units of its direction) to the shape, inf where it misses."""
    o, d = _canonical(shape, np.asarray(origins, float), np.asarray(directions, float))
    kind = shape.kind
    if kind == "sphere":
        t = _quadratic(np.sum(d * d, -1), np.sum(o * d, -1), np.sum(o * o, -1) - 1.0)
        return _first(t, np.isfinite(t))
    if kind == "box":
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (-1.0 - o) / d, (1.0 - o) / d
        near = np.nanmax(np.minimum(t0, t1), axis=-1)
        far = np.nanmin(np.maximum(t0, t1), axis=-1)
        t = np.stack([near, far], axis=-1)
        return _first(t, (near <= far)[:, None])
    if kind == "poly":   # the plane z = 0, inside by the crossings of a ray along x
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[:, 2] / d[:, 2]
        at = o[:, :2] + t[:, None] * d[:, :2]
        corners = np.asarray(shape.outline)
        inside = np.zeros(len(t), bool)
        for a, b in zip(np.roll(corners, 1, axis=0), corners):
            with np.errstate(divide="ignore", invalid="ignore"):
                crossing = ((b[1] > at[:, 1]) != (a[1] > at[:, 1])) & (
                    at[:, 0] < a[0] + (at[:, 1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]))
            inside ^= crossing
        return _first(t[:, None], (inside & np.isfinite(t))[:, None])
    if kind in ("disc", "plane"):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -o[:, 2] / d[:, 2]
        at = o + t[:, None] * d
        inside = np.ones(len(t), bool) if kind == "plane" else \
            np.sum(at[:, :2] ** 2, -1) <= 1.0
        return _first(t[:, None], (inside & np.isfinite(t))[:, None])
    if kind in ("cylinder", "cone"):
        slope = 0.0 if kind == "cylinder" else 1.0
        rim = 1.0 if kind == "cylinder" else 0.0
        # x^2 + y^2 = rim + slope z^2
        t = _quadratic(np.sum(d[:, :2] ** 2, -1) - slope * d[:, 2] ** 2,
                       np.sum(o[:, :2] * d[:, :2], -1) - slope * o[:, 2] * d[:, 2],
                       np.sum(o[:, :2] ** 2, -1) - slope * o[:, 2] ** 2 - rim)
        z = o[:, 2:3] + t * d[:, 2:3]
        low = 0.0 if kind == "cylinder" else shape.parameter
        return _first(t, np.isfinite(t) & (z >= low) & (z <= 1.0))
    assert kind == "torus"
    tube = shape.parameter
    best = np.full(len(o), np.inf)
    for index, (start, way) in enumerate(zip(o, d)):
        # ((x^2 + y^2 + z^2 + 1 - tube^2)^2 - 4 (x^2 + y^2)) along the ray, a quartic in t
        square = np.polynomial.Polynomial([start @ start + 1.0 - tube * tube, 2.0 * start @ way,
                                           way @ way])
        around = np.polynomial.Polynomial([start[:2] @ start[:2], 2.0 * start[:2] @ way[:2],
                                           way[:2] @ way[:2]])
        roots = (square * square - 4.0 * around).roots()
        real = roots[np.abs(roots.imag) < 1e-7].real
        real = real[real > 0.0]
        if len(real):
            best[index] = real.min()
    return best


def shape_normals(shape: Shape, points: np.ndarray) -> np.ndarray:
    """The unit normals out of the shape at points on it (a disc's and a plane's own), the
    canonical normal turned by the inverse transform's transpose."""
    to_shape = shape.to_shape()
    p = np.asarray(points, float) @ to_shape[:3, :3].T + to_shape[:3, 3]
    if shape.kind == "sphere":
        n = p
    elif shape.kind == "box":
        axis = np.argmax(np.abs(p), axis=-1)
        n = np.zeros_like(p)
        n[np.arange(len(p)), axis] = np.sign(p[np.arange(len(p)), axis])
    elif shape.kind in ("disc", "plane", "poly"):
        n = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    elif shape.kind == "cylinder":
        n = p * [1.0, 1.0, 0.0]
    elif shape.kind == "cone":   # the gradient of x^2 + y^2 - z^2
        n = p * [1.0, 1.0, -1.0]
    else:   # torus: from the nearest point of the tube's circle
        around = np.linalg.norm(p[:, :2], axis=-1, keepdims=True)
        n = p - np.concatenate([p[:, :2] / around, np.zeros((len(p), 1))], axis=-1)
    world = n @ to_shape[:3, :3]
    return world / np.linalg.norm(world, axis=-1, keepdims=True)
