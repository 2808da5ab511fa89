"""Rayshade's primitives as the trace mode intersects them: each a canonical shape, placed by an
affine transform (libobj's own way: a cylinder is the unit tube about z, moved into place).

The canonical shapes, in their own coordinates:
- sphere: the unit sphere about the origin
- box: the cube from -1 to 1 on each axis
- disc: the unit disc in z = 0 (its normal +z)
- cylinder: the open tube x^2 + y^2 = 1, 0 <= z <= 1
- cone: the open cone x^2 + y^2 = z^2, `parameter` <= z <= 1 (Rayshade's cone.c: its apex at
  the origin, its wider end's radius 1)
- torus: swept radius 1 about z, tube radius `parameter`
- plane: z = 0 (its normal +z), without end
- poly: z = 0 within `outline` (its corners in the shape's x, y; its normal +z): Rayshade's
  polygon (poly.c), in its Newell plane through its first corner, inside where its
  outline, seen along the normal's largest axis, holds the point; so a poly not in one plane
  is its corners moved along that axis into the plane

The raster modes draw the tessellated mesh that carries a Shape; the trace mode's rays meet the
shape itself (wgsl/trace/shapes.wgsl). Polygons, triangles and meshes are exact as triangles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SHAPE_KINDS: tuple[str, ...] = ("sphere", "box", "disc", "cylinder", "cone", "torus", "plane",
                                 "poly")
# An unbounded plane's box in the hierarchy: far beyond any ray's reach, short of float32's end.
UNBOUNDED = 1e30


def perpendicular_frame(axis: np.ndarray) -> np.ndarray:
    """Columns: two unit vectors perpendicular to `axis` and to each other, then the unit axis
    (the frame every primitive is placed in, tessellated or exact)."""
    w = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    helper = np.array([1.0, 0.0, 0.0]) if abs(w[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(w, helper)
    u /= np.linalg.norm(u)
    return np.column_stack([u, np.cross(w, u), w])


def rayshade_frame(axis: np.ndarray) -> np.ndarray:
    """Columns: the frame Rayshade's CoordSysTransform (transform.c) places a cylinder, cone or
    torus in, its third the unit `axis`: the rotation about (y, -x, 0) (x where the axis lies
    along z) that takes z to the axis. Their (u, v) (cylinder.c and the rest) are measured in it."""
    up = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    turn = np.array([1.0, 0.0, 0.0]) if 1.0 - abs(up[2]) < 1e-5 else np.array([up[1], -up[0], 0.0])
    x, y, z = turn / np.linalg.norm(turn)
    angle = -np.arccos(np.clip(up[2], -1.0, 1.0))
    c, s = np.cos(angle), np.sin(angle)
    # (RotationMatrix's rows, for row vectors: each the image of an axis)
    rows = np.array([
        [x * x + (1 - x * x) * c, x * y * (1 - c) + z * s, x * z * (1 - c) - y * s],
        [x * y * (1 - c) - z * s, y * y + (1 - y * y) * c, y * z * (1 - c) + x * s],
        [x * z * (1 - c) + y * s, y * z * (1 - c) - x * s, z * z + (1 - z * z) * c]])
    return rows.T


def coordsys_frame(normal: np.ndarray) -> np.ndarray:
    """Columns: the axes Rayshade's VecCoordSys (vecmath.c) gives a plane's normal (a plane's
    (u, v) in plane.c): u = (-ny, nx, 0) made unit (else (nz, 0, -nx)), v = n x u, then n."""
    n = np.asarray(normal, np.float64) / np.linalg.norm(normal)
    u = np.array([-n[1], n[0], 0.0])
    if np.linalg.norm(u) == 0.0:
        u = np.array([n[2], 0.0, -n[0]])
    u /= np.linalg.norm(u)
    return np.column_stack([u, np.cross(n, u), n])


def _placed(linear: np.ndarray, origin: np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = linear, origin
    return matrix


@dataclass(frozen=True, eq=False)
class Shape:
    """A canonical shape of `kind` (SHAPE_KINDS) moved into the world by `to_world` (4 x 4
    affine, its linear part invertible); `placement` takes its coordinates into Rayshade's
    primitive space, where its (u, v) are measured (the primitive before the transforms
    written after it): to_world as made, kept as the shape is moved."""

    kind: str
    to_world: np.ndarray
    parameter: float = 0.0
    outline: np.ndarray | None = None   # a poly's corners (N, 2), in its own x, y
    placement: np.ndarray | None = None   # None: to_world

    def __post_init__(self) -> None:
        if self.placement is None:
            object.__setattr__(self, "placement", np.asarray(self.to_world, np.float64))

    def transformed(self, matrix: np.ndarray) -> Shape:
        return Shape(self.kind, np.asarray(matrix, np.float64) @ self.to_world, self.parameter,
                     self.outline, self.placement)

    def to_primitive(self) -> np.ndarray:
        """The 4 x 4 affine transform from the world into Rayshade's primitive space."""
        assert self.placement is not None
        return self.placement @ self.to_shape()

    def to_shape(self) -> np.ndarray:
        """The 4 x 4 affine transform from the world into the shape's coordinates."""
        return np.linalg.inv(self.to_world)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The world box round the shape (UNBOUNDED across a plane, but along an axis its
        normal lies on)."""
        if self.kind == "plane":
            normal = self.normal_transform() @ np.array([0.0, 0.0, 1.0])
            low, high = np.full(3, -UNBOUNDED), np.full(3, UNBOUNDED)
            flat = np.abs(normal) >= np.linalg.norm(normal) * (1.0 - 1e-12)
            low[flat] = high[flat] = self.to_world[:3, 3][flat]
            return low, high
        if self.kind == "poly":
            assert self.outline is not None
            corners = np.column_stack([self.outline, np.zeros(len(self.outline))])
            world = corners @ self.to_world[:3, :3].T + self.to_world[:3, 3]
            return world.min(axis=0), world.max(axis=0)
        reach = 1.0 + self.parameter
        low, high = {"sphere": ((-1, -1, -1), (1, 1, 1)), "box": ((-1, -1, -1), (1, 1, 1)),
                     "disc": ((-1, -1, 0), (1, 1, 0)), "cylinder": ((-1, -1, 0), (1, 1, 1)),
                     "cone": ((-1, -1, self.parameter), (1, 1, 1)),
                     "torus": ((-reach, -reach, -self.parameter),
                               (reach, reach, self.parameter))}[self.kind]
        corners = np.array([[(high if (i >> k) & 1 else low)[k] for k in range(3)]
                            for i in range(8)], np.float64)
        world = corners @ self.to_world[:3, :3].T + self.to_world[:3, 3]
        return world.min(axis=0), world.max(axis=0)

    def normal_transform(self) -> np.ndarray:
        """What turns the shape's normals into the world's (the inverse's transpose)."""
        return np.linalg.inv(self.to_world[:3, :3]).T


def sphere_shape(radius: float, centre: np.ndarray) -> Shape:
    return Shape("sphere", _placed(np.eye(3) * radius, centre))


def box_shape(low: np.ndarray, high: np.ndarray) -> Shape | None:
    """None for a box flat along an axis (its triangles stand for it)."""
    low, high = np.minimum(low, high), np.maximum(low, high)
    if np.any(high - low <= 0.0):
        return None
    return Shape("box", _placed(np.diag((high - low) / 2.0), (low + high) / 2.0))


def disc_shape(radius: float, centre: np.ndarray, normal: np.ndarray) -> Shape:
    frame = perpendicular_frame(normal)
    return Shape("disc", _placed(frame * np.array([radius, radius, 1.0]), centre))


def cone_shape(base_radius: float, base: np.ndarray, apex_radius: float,
               apex: np.ndarray) -> Shape:
    """Rayshade's cone.c: the narrower end made the base, the cone carried on to its apex
    (a cylinder where the radii are equal)."""
    base, apex = np.asarray(base, np.float64), np.asarray(apex, np.float64)
    length = float(np.linalg.norm(apex - base))
    if apex_radius < base_radius:
        base, apex, base_radius, apex_radius = apex, base, apex_radius, base_radius
    frame = rayshade_frame(apex - base)
    if apex_radius - base_radius <= 1e-12 * max(apex_radius, 1e-300):
        return Shape("cylinder", _placed(frame * np.array([base_radius, base_radius,
                                                            length]), base))
    slope = (apex_radius - base_radius) / length   # the radius's growth along the axis
    before = base_radius / slope                   # from the cone's apex to its base
    total = before + length
    return Shape("cone", _placed(frame * np.array([apex_radius, apex_radius, total]),
                                 base - before * frame[:, 2]), before / total)


def torus_shape(swept: float, tube: float, centre: np.ndarray, normal: np.ndarray) -> Shape:
    return Shape("torus", _placed(rayshade_frame(normal) * swept, centre), tube / swept)


def polygon_shape(points: np.ndarray, normal: np.ndarray) -> Shape:
    """Rayshade's poly.c: the plane through the first corner with the Newell `normal` (unit),
    the corners moved along the normal's largest axis into it (its point-in-polygon test
    drops that axis), in the plane's own coordinates."""
    points = np.asarray(points, np.float64)
    axis = int(np.argmax(np.abs(normal)))
    moved = points.copy()
    moved[:, axis] -= (points - points[0]) @ normal / normal[axis]
    frame = perpendicular_frame(normal)
    flat = (moved - points[0]) @ frame
    return Shape("poly", _placed(frame, points[0]), float(len(points)), flat[:, :2].copy())


def plane_shape(point: np.ndarray, normal: np.ndarray) -> Shape:
    return Shape("plane", _placed(coordsys_frame(normal), point))
