"""Rayshade's solid textures in numpy (libtext's checker.c, marble.c, wood.c, fbm.c, bump.c,
fbmbump.c, stripe.c and textaux.c; the mappings in mappings.py): the reference the tests trust; its twin is wgsl/model/textures.wgsl.

A material's textures, applied in order at a point, leave the surface there as three things:
which surface it is (0: the object's own, k: the k-th checker's or stripe's), the colour that scales its
ambient and diffuse colours (the model's `colour`, 1 where nothing scales them) and the
shading normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wgshade.model.mappings import Mapped, mapped_uv
from wgshade.model.noise import chaos, dnoise3, fbm, vfbm
from wgshade.scene.materials import Material
from wgshade.scene.shapes import Shape
from wgshade.scene.textures import SURFACE_KINDS, SolidTexture


def texture_points(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """World points (..., 3) in the texture's space."""
    matrix = texture.to_texture
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def checker_odd(points: np.ndarray) -> np.ndarray:
    """checker.c: the cells where the whole parts of x, y and z (taken as 1 - p where p <= 0)
    sum to an odd number, which take the checker's surface."""
    whole = np.floor(np.where(points > 0.0, points, 1.0 - points)).astype(np.int64)
    return whole.sum(axis=-1) % 2 == 1


def marble_value(points: np.ndarray) -> np.ndarray:
    """textaux.c's Marble: ((sin(8 Chaos(p, 6) + 7 z) + 1) / 2)^0.77."""
    return (0.5 * (np.sin(8.0 * chaos(points, 6) + 7.0 * points[..., 2]) + 1.0)) ** 0.77


def wood_colour(points: np.ndarray) -> np.ndarray:
    """wood.c: the rings' colour (..., 3)."""
    noise = chaos(points, 7)
    t = np.sin(np.sin(8.0 * noise + 7.0 * points[..., 0] + 3.0 * points[..., 1]))
    layer = np.abs(t)
    perturb = np.abs(np.sin(40.0 * noise + 50.0 * points[..., 2]))
    brown = (0.5 * (layer + 1.0)) ** 0.6 * (0.6 * perturb + 0.3)
    green_layer = (0.5 * (layer + 1.0)) ** 0.6 * (0.2 * perturb + 0.8)
    green = 0.5 * np.abs(layer) ** 0.3
    red = (0.5 * brown + 0.35 * green_layer) * 2.0 * green
    blue = (0.25 * brown + 0.35 * green_layer) * 2.0 * green
    green = green * np.maximum(brown, green_layer) * (0.15 * perturb + 0.85)
    return np.stack([red, green, blue], axis=-1)


def fbm_value(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """fbm.c: offset where fBm is below thresh, else offset + scale (fBm - thresh)."""
    value = fbm(points, texture.omega, texture.value("lambda"), int(texture.value("octaves")))
    offset, scale, thresh = (texture.value(name) for name in ("offset", "scale", "thresh"))
    return np.where(value < thresh, offset, offset + scale * (value - thresh))


def mapped(texture: SolidTexture, value: np.ndarray) -> np.ndarray:
    """The colour (..., 3) a value scales by: its colour map's entry at int(255 value) (fbm.c
    clamps it to 0..255, marble.c takes values that lie in 0..1), or the value itself."""
    if texture.colormap is None:
        return np.repeat(value[..., None], 3, axis=-1)
    index = np.clip(np.trunc(255.0 * value), 0, 255).astype(np.int64)
    return texture.colormap[index]


def stripe_bump(texture: SolidTexture, mapped: Mapped) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
    """stripe.c at each point: (on its surface, fu, fv). Each unit cell of (u, v) has the
    stripe's surface where u or v (their fractions) is below the width; beyond it, a bump of
    height `bump` (the slope fu or fv by the side of it: up the low sides, down the high)
    along the edges, to 2 widths in from the low sides and 1 from the high ones; flat
    within."""
    width, bump = texture.value("width"), texture.value("bump")
    u, v = mapped.u - np.floor(mapped.u), mapped.v - np.floor(mapped.v)
    flat = (u > 2 * width) & (v > 2 * width) & (u <= 1.0 - width) & (v <= 1.0 - width)
    stripe = ~flat & ((u < width) | (v < width))
    u, v = (u - width) / (1.0 - width), (v - width) / (1.0 - width)
    below, left = v < u, v < 1.0 - u
    fu = np.where(below, np.where(left, 0.0, bump), np.where(left, -bump, 0.0))
    fv = np.where(below, np.where(left, -bump, 0.0), np.where(left, 0.0, bump))
    edge = ~flat & ~stripe
    return stripe, np.where(edge, fu, 0.0), np.where(edge, fv, 0.0)


def make_bump(normal: np.ndarray, mapped: Mapped, fu: np.ndarray, fv: np.ndarray
              ) -> np.ndarray:
    """vecmath.c's MakeBump: n + fu (n x dpdv) - fv (n x dpdu), made unit."""
    return unit(normal + fu[..., None] * np.cross(normal, mapped.dpdv)
                - fv[..., None] * np.cross(normal, mapped.dpdu))


@dataclass
class TexturedSurface:
    """What a material's textures leave at each point."""

    surface: np.ndarray   # (...,) int: 0 the material itself, k its k-th checker's surface
    colour: np.ndarray    # (..., 3): scales the surface's ambient and diffuse colours
    normal: np.ndarray    # (..., 3): the shading normal


def checker_surfaces(material: Material) -> list[Material]:
    """The surfaces a material's textures may put in place of its own: its own first."""
    return [material] + [texture.surface for texture in material.textures
                         if texture.kind in SURFACE_KINDS]  # type: ignore[misc]


def textured(material: Material, points: np.ndarray, normals: np.ndarray,
             shape: Shape | None = None) -> TexturedSurface:
    """The material's textures applied in order at world `points` with shading `normals`
    (..., 3) facing the ray, as Rayshade's TextApply applies them, on the primitive `shape`
    (None: a mesh's triangles)."""
    points = np.asarray(points, np.float64)
    surface = np.zeros(points.shape[:-1], np.int64)
    colour = np.ones(points.shape)
    normal = np.array(normals, np.float64)
    checkers = 0
    for texture in material.textures:
        at = texture_points(texture, points)
        if texture.kind == "checker":
            checkers += 1
            odd = checker_odd(at)
            surface = np.where(odd, checkers, surface)
            colour = np.where(odd[..., None], 1.0, colour)   # a new surface, unscaled
        elif texture.kind == "marble":
            colour = colour * mapped(texture, marble_value(at))
        elif texture.kind == "wood":
            colour = colour * wood_colour(at)
        elif texture.kind == "fbm":
            colour = colour * mapped(texture, fbm_value(texture, at))
        elif texture.kind == "bump":
            normal = unit(normal + texture.value("size") * dnoise3(at))
        elif texture.kind == "stripe":
            checkers += 1
            found = mapped_uv(texture, points, normals, shape)
            stripe, fu, fv = stripe_bump(texture, found)
            surface = np.where(stripe, checkers, surface)
            colour = np.where(stripe[..., None], 1.0, colour)
            bumped = make_bump(normal, found, fu, fv)
            normal = np.where(stripe[..., None], normal, bumped)
        elif texture.kind == "fbmbump":
            displacement = vfbm(at, texture.omega, texture.value("lambda"),
                                int(texture.value("octaves")))
            normal = unit(normal + texture.value("offset")
                          + texture.value("scale") * displacement)
    return TexturedSurface(surface, colour, normal)


def unit(vectors: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(length > 0.0, length, 1.0)
