"""The numpy twins of Rayshade's mappings and stripe texture (wgshade/model/mappings.py,
textures.py) against values worked out by hand from mapping.c, the primitives' UV functions
and stripe.c."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wgshade.model.mappings import mapped_uv, triangle_uv
from wgshade.model.textures import stripe_bump, textured
from wgshade.scene import shapes
from wgshade.scene.errors import InputError
from wgshade.scene.materials import Material
from wgshade.scene.textures import Mapping, SolidTexture

UP = np.array([[0.0, 0.0, 1.0]])


def uv_of(texture: SolidTexture, point, shape=None, facing=UP) -> tuple[float, float]:
    found = mapped_uv(texture, np.array([point], float), np.asarray(facing, float), shape)
    return float(found.u[0]), float(found.v[0])


def stripe(mapping: Mapping | None = None, own: np.ndarray | None = None, width=0.1,
           bump=0.0) -> SolidTexture:
    own = np.eye(4) if own is None else own
    return SolidTexture("stripe", own, (width, bump), Material(), mapping=mapping, own=own)


def test_a_spheres_uv_is_its_latitude_and_longitude():
    """sphere.c: v = acos(-z) / pi (0 at the bottom); u = acos(x / sin phi) / 2 pi, 1 less
    that where y <= 0; u = 0 at the poles."""
    sphere = shapes.sphere_shape(2.0, np.array([1.0, 0.0, 0.0]))
    texture = stripe()
    assert uv_of(texture, [3, 0, 0], sphere) == pytest.approx((1.0, 0.5))   # y = 0: 1 - 0
    assert uv_of(texture, [1, 2, 0], sphere) == pytest.approx((0.25, 0.5))
    assert uv_of(texture, [1, -2, 0], sphere) == pytest.approx((0.75, 0.5))
    s = math.sqrt(0.5)
    assert uv_of(texture, [1, 2 * s, 2 * s], sphere) == pytest.approx((0.25, 0.75))
    assert uv_of(texture, [1, 0, -2], sphere) == pytest.approx((0.0, 0.0))
    # a texture's own `scale 0.25 0.5 1`: (u, v) by its inverse, 4 u and 2 v
    scaled = stripe(own=np.diag([4.0, 2.0, 1.0, 1.0]))
    assert uv_of(scaled, [1, 2, 0], sphere) == pytest.approx((1.0, 1.0))


def test_cylinder_disc_plane_poly_and_box_uv():
    cylinder = shapes.cone_shape(0.5, np.array([0, 0, 1.0]), 0.5, np.array([0, 0, 3.0]))
    texture = stripe()
    # cylinder.c: u round the axis from x, v along it from the base (0) to the apex (1)
    assert uv_of(texture, [0, 0.5, 2], cylinder) == pytest.approx((0.25, 0.5))
    assert uv_of(texture, [-0.5, 0, 1.5], cylinder) == pytest.approx((0.5, 0.25))
    disc = shapes.disc_shape(2.0, np.array([0, 0, 0.0]), np.array([0, 0, 1.0]))
    # disc.c: v = distance / radius, u round its centre
    assert uv_of(texture, [0, 1, 0], disc) == pytest.approx((0.25, 0.5))
    # plane.c: (u, v) along VecCoordSys's axes from the plane's point: for z up, x and y;
    # seen from below, u turns (the normal it is given faces the ray)
    plane = shapes.plane_shape(np.array([1.0, 1.0, 0.0]), np.array([0, 0, 1.0]))
    assert uv_of(texture, [3, 4, 0], plane) == pytest.approx((2.0, 3.0))
    assert uv_of(texture, [3, 4, 0], plane, -UP) == pytest.approx((-2.0, 3.0))
    tilted = shapes.plane_shape(np.zeros(3), np.array([0, 1.0, 0]))   # u = -x, v = n x u = z
    assert uv_of(texture, [2, 0, 5], tilted, [[0, 1, 0]]) == pytest.approx((-2.0, 5.0))
    # poly.c: its own x and y
    poly = shapes.polygon_shape(np.array([[0, 0, 1.0], [2, 0, 1], [0, 2, 1]]),
                                np.array([0, 0, 1.0]))
    assert uv_of(texture, [0.5, 0.7, 1], poly) == pytest.approx((0.5, 0.7))
    box = shapes.box_shape(np.zeros(3), np.ones(3))   # no UV function: (0, 0)
    assert uv_of(texture, [0.5, 0.5, 1], box) == pytest.approx((0.0, 0.0))


def test_a_triangles_uv_by_its_barycentrics():
    """triangle.c's TriangleUV: the weights normalised; without vertex uvs v is the third
    corner's weight and u = b1 / (b0 + b1) (0 at the third corner); with them, their blend."""
    weights = np.array([[0.2, 0.3, 0.5], [0.4, 0.6, 1.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0], [0.25, 0.75, 0.0]])
    u, v = triangle_uv(weights)
    np.testing.assert_allclose(u, [0.6, 0.6, 0.0, 0.0, 1.0, 0.75])
    np.testing.assert_allclose(v, [0.5, 0.5, 1.0, 0.0, 0.0, 0.0])
    corners = np.array([[0.1, 0.2], [0.9, 0.2], [0.1, 0.8]])
    u, v = triangle_uv(weights[:3], np.broadcast_to(corners, (3, 3, 2)))
    # 0.2 * 0.1 + 0.3 * 0.9 + 0.5 * 0.1 = 0.34; 0.2 * 0.2 + 0.3 * 0.2 + 0.5 * 0.8 = 0.5
    np.testing.assert_allclose(u, [0.34, 0.34, 0.1])
    np.testing.assert_allclose(v, [0.5, 0.5, 0.8])
    # map uv on a mesh's triangle reads it (moved by the texture's own transform, which here
    # doubles (u, v)), (0, 0) where not given
    own = np.diag([2.0, 2.0, 1.0, 1.0])
    texture = stripe(Mapping("uv"), own)
    found = mapped_uv(texture, np.zeros((1, 3)), UP, None, (np.array([0.3]), np.array([0.5])))
    assert (float(found.u[0]), float(found.v[0])) == pytest.approx((0.6, 1.0))
    assert uv_of(stripe(Mapping("uv")), [0.3, 0.2, 0.0]) == (0.0, 0.0)


def test_cone_and_torus_uv():
    cone = shapes.cone_shape(0.0, np.array([0, 0, 0.0]), 1.0, np.array([0, 0, 2.0]))
    texture = stripe()
    # cone.c: v from the narrow end's 0 to the wide end's 1 (here the apex, start 0)
    assert uv_of(texture, [0, -0.5, 1], cone) == pytest.approx((0.75, 0.5))
    torus = shapes.torus_shape(2.0, 0.5, np.zeros(3), np.array([0, 0, 1.0]))
    # torus.c: u round the axis (1 less where y < 0: at y = 0, 0, where a sphere's is 1);
    # v = acos(-(r - a) / b) / 2 pi, 1 less where z > 0
    assert uv_of(texture, [2.5, 0, 0], torus) == pytest.approx((0.0, 0.5))
    assert uv_of(texture, [0, 2, 0.5], torus) == pytest.approx((0.25, 0.75))
    assert uv_of(texture, [0, -1.5, 0], torus) == pytest.approx((0.75, 0.0))


def test_spherical_cylindrical_and_planar_mappings():
    """mapping.c, in model space: about the centre with the u axis where u = 0 (spherical and
    cylindrical), or the point's coordinates along the axes (planar, whose centre Rayshade
    leaves out)."""
    spherical = stripe(Mapping("spherical", (1, 0, 0), (0, 0, 1), (0, 1, 0)))
    # axes: up z, v = up x u = -x, u = v x up = y
    assert uv_of(spherical, [1, 1, 0]) == pytest.approx((1.0, 0.5))   # ny = 0: 1 - 0
    assert uv_of(spherical, [0, 0, 0]) == pytest.approx((0.25, 0.5))  # along v (-x)
    assert uv_of(spherical, [1, 0, -3]) == pytest.approx((0.0, 0.0))
    cylindrical = stripe(Mapping("cylindrical", (0, 0, 1), (0, 0, 2), (1, 0, 0)))
    assert uv_of(cylindrical, [0, -2, 4]) == pytest.approx((0.75, 3.0))
    planar = stripe(Mapping("planar", (9, 9, 9), (0, 2, 0), (1, 0, 1)))
    # p = u (1, 0, 1) + v (0, 2, 0) + w (2, 0, -2)
    assert uv_of(planar, [3, 4, 3]) == pytest.approx((3.0, 2.0))
    assert uv_of(stripe(Mapping("planar")), [3, 4, 5]) == pytest.approx((3.0, 4.0))
    with pytest.raises(InputError, match="degenerate"):
        Mapping("spherical", (0, 0, 0), (0, 0, 1), (0, 0, 2))


def test_stripe_surface_and_bump_regions():
    """stripe.c, width 0.1: its surface where u or v < 0.1; flat where both lie in
    (0.2, 0.9]; else the bump's slope, its side by the diagonals of the cell beyond 0.1."""
    texture = stripe(width=0.1, bump=0.5)

    class At:
        def __init__(self, u, v):
            self.u, self.v = np.array([u], float), np.array([v], float)

    def region(u, v):
        on, fu, fv = stripe_bump(texture, At(u, v))  # type: ignore[arg-type]
        return bool(on[0]), float(fu[0]), float(fv[0])

    assert region(0.05, 0.5) == (True, 0.0, 0.0)
    assert region(3.5, -1.95) == (True, 0.0, 0.0)    # fractions: 0.5, 0.05
    assert region(0.5, 0.5) == (False, 0.0, 0.0)
    assert region(0.15, 0.5) == (False, -0.5, 0.0)   # left
    assert region(0.95, 0.5) == (False, 0.5, 0.0)    # right
    assert region(0.5, 0.15) == (False, 0.0, -0.5)   # bottom
    assert region(0.5, 0.95) == (False, 0.0, 0.5)    # top


def test_stripe_bumps_the_normal_along_dpdu_and_puts_its_surface():
    """On the plane z = 0 (dpdu x, dpdv y): at u = 0.95 (right, fu = bump) MakeBump gives
    n + fu (n x dpdv) = (0, 0, 1) + 0.5 (-1, 0, 0), made unit."""
    plane = shapes.plane_shape(np.zeros(3), np.array([0, 0, 1.0]))
    red = Material(diffuse=(1, 0, 0))
    texture = SolidTexture("stripe", values=(0.1, 0.5), surface=red)
    points = np.array([[0.95, 0.5, 0], [0.05, 0.5, 0], [0.5, 0.5, 0]])
    result = textured(Material(textures=(texture,)), points, np.tile(UP, (3, 1)), plane)
    assert result.surface.tolist() == [0, 1, 0]
    np.testing.assert_allclose(result.normal[0], np.array([-0.5, 0, 1]) / math.hypot(0.5, 1))
    np.testing.assert_allclose(result.normal[1:], np.tile(UP, (2, 1)))
