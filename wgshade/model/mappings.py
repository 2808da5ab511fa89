"""Rayshade's mappings of a shading point to a texture's (u, v) in numpy (mapping.c, texture.c's
TextToUV and each primitive's UV function: sphere.c, disc.c, cylinder.c, cone.c, torus.c,
plane.c, poly.c, triangle.c; box.c has none: (0, 0)): the reference the tests trust; its twin is
wgsl/model/mappings.wgsl.

(u, v) come with dpdu and dpdv, the surface's directions of growing u and v, which bumps
perturb the normal along. Where Rayshade leaves them unset (a spherical mapping, a cone's
dpdv) the surface's own directions stand for them; where it moves one twice (a cone's dpdu, a
torus's dpdv) it is moved once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wgshade.scene.shapes import SHAPE_KINDS, Shape
from wgshade.scene.textures import SolidTexture

EPSILON = 1e-5   # Rayshade's (common.h)


@dataclass
class Mapped:
    u: np.ndarray      # (...,)
    v: np.ndarray      # (...,)
    dpdu: np.ndarray   # (..., 3), unit, in the world
    dpdv: np.ndarray   # (..., 3)


def affine(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def unit(vectors: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(length > 0.0, length, 1.0)


def around(cosine: np.ndarray, below: np.ndarray) -> np.ndarray:
    """Rayshade's angle as a share of a turn: acos(cosine) / 2 pi (0 above 1, 1/2 below -1),
    1 less it where `below` (the sine is negative)."""
    share = np.where(cosine > 1.0, 0.0, np.where(cosine < -1.0, 0.5,
                                                 np.arccos(np.clip(cosine, -1.0, 1.0))
                                                 / (2.0 * np.pi)))
    return np.where(below, 1.0 - share, share)


def sphere_uv(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sphere.c's and mapping.c's spherical (u, v) of unit `n` (..., 3) in the sphere's axes:
    v = acos(-z) / pi; u from x / sin(phi) round z (0 at the poles)."""
    phi = np.arccos(np.clip(-n[..., 2], -1.0, 1.0))
    v = phi / np.pi
    with np.errstate(divide="ignore", invalid="ignore"):
        u = around(n[..., 0] / np.sin(phi), n[..., 1] <= 0.0)
    pole = (np.abs(v) < EPSILON) | (np.abs(v - 1.0) < EPSILON)
    return np.where(pole, 0.0, u), v


def triangle_uv(weights: np.ndarray, corner_uvs: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """triangle.c's TriangleUV from each point's barycentric `weights` (..., 3) of the
    triangle's corners as written: the corners' (u, v) `corner_uvs` (..., 3, 2) blended by
    them, or without those v the third corner's weight and u the second's share of the first
    two's (0 where v is 1)."""
    b = weights / np.sum(weights, axis=-1, keepdims=True)
    if corner_uvs is not None:
        blended = np.sum(b[..., None] * corner_uvs, axis=-2)
        return blended[..., 0], blended[..., 1]
    v = b[..., 2]
    first_two = b[..., 0] + b[..., 1]
    apex = np.abs(v - 1.0) < EPSILON
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(apex, 0.0, b[..., 1] / np.where(apex, 1.0, first_two))
    return u, v


def primitive_point(texture: SolidTexture, shape: Shape) -> np.ndarray:
    """4 x 4: world points into the primitive space where Rayshade finds the primitive's
    (u, v). TextApply composes its primitive-to-texture transform in the wrong order (the
    texture's own transform first), so the point it takes there is the model point moved by
    the texture's own transform, then into primitive space, then by the texture's inverse:
    the point itself only where the texture has no transform or one the primitive's
    commutes with."""
    own = texture.own
    model_to_primitive = shape.to_primitive() @ np.linalg.inv(texture.to_model())
    return np.linalg.inv(own) @ model_to_primitive @ own @ texture.to_model()


def primitive_uv(shape: Shape | None, to_primitive: np.ndarray, points: np.ndarray,
                 facing: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The primitive's own (u, v) at world `points` (taken into its space by `to_primitive`),
    with dpdu and dpdv in its primitive space (not unit). `facing`: the normals there facing
    the ray (a plane's u and a disc's dpdu follow the side seen)."""
    shape_of = np.zeros(points.shape)
    zeros = np.zeros(points.shape[:-1])
    e_x, e_y = shape_of + [1.0, 0.0, 0.0], shape_of + [0.0, 1.0, 0.0]
    if shape is None or shape.kind == "box":
        return zeros, zeros, e_x, e_y
    assert shape.placement is not None
    prim = affine(to_primitive, points)
    c = affine(np.linalg.inv(shape.placement), prim)
    linear = shape.placement[:3, :3]
    side = np.sign(facing @ shape.normal_transform()[:, 2])[..., None]
    side = np.where(side == 0.0, 1.0, side)
    kind = shape.kind
    if kind == "poly":
        return prim[..., 0], prim[..., 1], e_x, e_y
    x, y, z = c[..., 0], c[..., 1], c[..., 2]
    tangent = np.stack([-y, x, zeros], axis=-1)   # round the axis
    if kind == "sphere":
        n = unit(c)
        u, v = sphere_uv(n)
        dpdu = unit(np.stack([-n[..., 1], n[..., 0], zeros], axis=-1))
        return u, v, dpdu @ linear.T, np.cross(n, dpdu) @ linear.T
    if kind == "plane":
        return side[..., 0] * x, y, side * e_x @ linear.T, e_y @ linear.T
    radius = np.hypot(x, y)
    if kind == "disc":
        centre = shape.placement[:3, 3]
        distance = np.linalg.norm(prim - centre, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(np.abs(prim[..., 0] / distance) > 1.0, 0.5,
                         around(prim[..., 0] / distance, prim[..., 1] < 0.0))
        at_centre = distance ** 2 < EPSILON
        dpdv = np.stack([x, y, zeros], axis=-1)
        dpdu = np.cross(dpdv, side * [0.0, 0.0, 1.0])
        return (np.where(at_centre, 0.0, u), np.where(at_centre, 0.0, radius),
                dpdu @ linear.T, dpdv @ linear.T)
    with np.errstate(divide="ignore", invalid="ignore"):
        if kind == "cylinder":
            u = around(x / radius, y < 0.0)
            return u, z, tangent @ linear.T, (shape_of + [0.0, 0.0, 1.0]) @ linear.T
        if kind == "cone":
            start = shape.parameter
            u = np.where(z < EPSILON, 0.0, around(x / z, (y < 0.0) & (np.abs(x / z) <= 1.0)))
            return u, (z - start) / (1.0 - start), tangent @ linear.T, c @ linear.T
        assert kind == "torus", kind
        u = around(x / radius, y < 0.0)
        cosphi = -(radius - 1.0) / shape.parameter
        v = around(cosphi, z > 0.0)
        ring = c - np.stack([x, y, zeros], axis=-1) / radius[..., None]
        dpdv = np.cross(side * unit(ring), tangent)
        return u, v, tangent @ linear.T, dpdv @ linear.T


def object_uv(texture: SolidTexture, model: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A spherical, cylindrical or planar mapping's (u, v) of model points, with its dpdu and
    dpdv in model space."""
    mapping = texture.mapping
    assert mapping is not None
    n = affine(mapping.rows(), model)
    rows = mapping.rows()[:, :3]
    if mapping.kind == "planar":
        dpdu = np.broadcast_to(unit(np.array(mapping.uaxis)), model.shape)
        dpdv = np.broadcast_to(unit(np.array(mapping.up)), model.shape)
        return n[..., 0], n[..., 1], dpdu, dpdv
    if mapping.kind == "spherical":
        unit_n = unit(n)
        u, v = sphere_uv(unit_n)
        at_centre = np.linalg.norm(n, axis=-1) == 0.0
        across = unit(np.cross(rows[2], unit_n @ rows))
        return (np.where(at_centre, 0.0, u), np.where(at_centre, 0.0, v), across,
                np.cross(unit_n @ rows, across))
    radius = np.hypot(n[..., 0], n[..., 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(radius < EPSILON, 0.0, around(n[..., 0] / radius, n[..., 1] < 0.0))
    return (u, n[..., 2], unit(np.cross(rows[2], model)),
            np.broadcast_to(rows[2], model.shape))


def mapped_uv(texture: SolidTexture, points: np.ndarray, facing: np.ndarray,
              shape: Shape | None = None,
              triangle: tuple[np.ndarray, np.ndarray] | None = None) -> Mapped:
    """TextToUV: the texture's (u, v) at world `points` (..., 3) on the primitive `shape`
    (None: a mesh's triangle, whose (u, v) there is `triangle`, triangle_uv's: (0, 0) where
    not given), with `facing` the normals there facing the ray; dpdu and dpdv unit in the
    world (a triangle's: the world's x and y, not Rayshade's)."""
    assert texture.mapping is not None
    to_model = texture.to_model()
    model = affine(to_model, points)
    if texture.mapping.kind == "uv":
        to_primitive = np.eye(4) if shape is None else primitive_point(texture, shape)
        u, v, dpdu, dpdv = primitive_uv(shape, to_primitive, points, facing)
        if shape is None and triangle is not None:
            u, v = np.broadcast_to(triangle[0], u.shape), np.broadcast_to(triangle[1], v.shape)
    else:
        u, v, dpdu, dpdv = object_uv(texture, model)
    # (Rayshade moves either's directions from primitive space into model space)
    world = primitive_to_world(shape)[:3, :3]
    dpdu, dpdv = dpdu @ world.T, dpdv @ world.T
    # (u, v, 0) moved by the texture's own inverse transform; dpdu and dpdv by its transform,
    # in the frame (dpdu, dpdv, normal)
    own = texture.own
    moved_u = own[0, 0] * u + own[0, 1] * v + own[0, 3]
    moved_v = own[1, 0] * u + own[1, 1] * v + own[1, 3]
    forward = np.linalg.inv(own)[:3, :3]
    normal = unit(facing)
    frame = np.stack([dpdu, dpdv, normal], axis=-1)   # (..., 3, 3): columns
    return Mapped(moved_u, moved_v, unit(frame @ forward[:, 0]), unit(frame @ forward[:, 1]))


def primitive_to_world(shape: Shape | None) -> np.ndarray:
    """4 x 4: from the primitive's space (a mesh's: the world) into the world."""
    return np.eye(4) if shape is None else np.linalg.inv(shape.to_primitive())


def primitive_kind(shape: Shape | None) -> int:
    """The shape's kind as the device numbers it (SHAPE_KINDS), -1 for none."""
    return -1 if shape is None else SHAPE_KINDS.index(shape.kind)
