"""Rayshade's blob (metaballs), tessellated by marching tetrahedra: its surface against the
field it is the level set of, closed and turned outwards, and its picture against
Rayshade's own, which solves for the surface along each ray."""

from __future__ import annotations

import numpy as np
import pytest
from reference import smooth_pixels, traced_like_rayshade

from wgshade import InputError
from wgshade.formats.rayfile import parse_scene
from wgshade.geometry.primitives import blob

BALLS = np.array([[1.0, 1.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.2, 0.0, 0.0],
                  [0.8, 0.7, 0.6, 0.8, 0.0]])


def field_by_hand(points: np.ndarray) -> np.ndarray:
    """Rayshade's blob.c: each ball adds c0 + c2 d^2 + c4 d^4 within its radius, with
    c2 = -2 c0 / r^2 and c4 = c0 / r^4."""
    total = np.zeros(len(points))
    for c0, r, *centre in BALLS:
        d2 = np.sum((points - centre) ** 2, axis=-1)
        total += np.where(d2 < r * r, c0 - 2 * c0 / r ** 2 * d2 + c0 / r ** 4 * d2 * d2, 0.0)
    return total


def test_the_surface_is_the_fields_level_set():
    mesh = blob(0.5, BALLS, 48)
    assert np.abs(field_by_hand(mesh.vertices) - 0.5).max() < 1e-5
    # the field falls outwards along each vertex normal (a little way out: lower; in: higher)
    step = 1e-3
    assert np.all(field_by_hand(mesh.vertices + step * mesh.normals) < 0.5)
    assert np.all(field_by_hand(mesh.vertices - step * mesh.normals) > 0.5)
    assert np.allclose(np.linalg.norm(mesh.normals, axis=-1), 1.0)


def test_the_surface_is_closed_and_wound_outwards():
    mesh = blob(0.5, BALLS, 40)
    directed = np.concatenate([mesh.faces[:, [0, 1]], mesh.faces[:, [1, 2]],
                               mesh.faces[:, [2, 0]]])
    # every edge twice, once each way: closed, and every face wound alike
    _, counts = np.unique(directed, axis=0, return_counts=True)
    assert counts.max() == 1
    _, undirected = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
    assert np.all(undirected == 2)
    corners = mesh.vertices[mesh.faces]
    winding = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    assert np.all(np.sum(winding * mesh.normals[mesh.faces].sum(axis=1), axis=-1) > 0)
    # and its volume, by the divergence theorem, is the field's inside, counted on a grid
    volume = np.sum(np.einsum("ij,ij->i", corners[:, 0], winding)) / 6.0
    axes = [np.linspace(-1.0, 2.2, 161), np.linspace(-1.0, 1.6, 131),
            np.linspace(-1.0, 1.0, 101)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 3)
    cell = np.prod([axis[1] - axis[0] for axis in axes])
    counted = np.sum(field_by_hand(grid) > 0.5) * cell
    assert abs(volume - counted) < 0.01 * counted


def test_one_ball_is_a_sphere():
    """One metaball alone: the sphere where s (1 - d^2/r^2)^2 = T, d = r sqrt(1 - sqrt(T/s))."""
    mesh = blob(0.25, np.array([[1.0, 2.0, 1.0, 2.0, 3.0]]), 32)
    radius = 2.0 * np.sqrt(1.0 - np.sqrt(0.25))
    assert np.abs(np.linalg.norm(mesh.vertices - (1, 2, 3), axis=-1) - radius).max() < 1e-6


@pytest.mark.parametrize("text, message", [
    ("blob 0.5", r"<scene>:1:1: .*at least one metaball"),
    ("blob 0.5 1 0 0 0 0", r"<scene>:1:1: .*strength and radius must be above 0"),
    ("blob 0 1 1 0 0 0", r"<scene>:1:1: .*threshold must be above 0"),
    ("blob 2 1 1 0 0 0", r"<scene>:1:1: .*reaches its threshold 2 nowhere"),
])
def test_bad_blobs_are_refused(text, message):
    with pytest.raises(InputError, match=message):
        parse_scene(text)


def test_blob_matches_rayshades_own_picture(renderer):
    """tests/rayshade/blob.png: Rayshade 4.0's picture of blob.ray (ray -S 1 -j), three
    metaballs on a floor. Rayshade finds the surface along each ray; wgshade draws its
    tessellation (by default in cells of 1/64 of its size): within a level away from edges
    and from where the shading is steep (Rayshade's picture changes by over 8 levels within
    a pixel: there a pixel's worth of difference in where the surface lies shows)."""
    traced, rayshade = traced_like_rayshade(renderer, "blob")
    smooth = smooth_pixels(rayshade, 8)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert smooth.mean() > 0.7
    assert off[smooth].max() <= 1, off[smooth].max()
    assert (off > 1).mean() < 0.01
