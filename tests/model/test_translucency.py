"""Rayshade's translucency (`translu K R G B STEXP`), the notes' incoherent transmission: a
light behind a surface comes through it, diffusely and as a transmitted highlight, in every
mode against wgshade.model.illumination; in the trace mode with the shadows of what lies between
the surface and the light behind it, against the numpy ray tracer; and against Rayshade."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from reference import smooth_pixels, traced_like_rayshade
from traced import BALL, traced_reference

from scenes import assert_matches, expected_pixels, hits_for, quad_scene
from wgshade.geometry.primitives import box, polygon
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Object, Scene

LAMP_SHADE = Material(ambient=(0.05, 0.05, 0.05), diffuse=(0.5, 0.5, 0.45),
                      specular=(0.3, 0.3, 0.3), specpow=20.0, translucency=0.8,
                      translucent=(0.9, 0.6, 0.3), stexp=8.0, body=(0.8, 0.9, 1.0))


@pytest.mark.parametrize("specular", ["phong", "blinn"])
def test_a_light_behind_comes_through_in_every_raster_mode(renderer, specular):
    scene = quad_scene(mode="phong", specular=specular,
                       lights=[Light.point((0.2, 0.3, -0.9)),
                               Light.point((-0.6, -0.8, 1.0), (0.3, 0.3, 0.3))])
    scene.objects[0] = Object(scene.objects[0].mesh, LAMP_SHADE)
    hits = hits_for(scene)
    for mode in ("flat", "gouraud", "phong"):
        image = renderer.render(scene, mode=mode)
        mask = hits.interior(1) if mode == "flat" else hits.smooth_interior()
        assert_matches(image, expected_pixels(replace(scene, options=replace(
            scene.options, mode=mode)), hits, mode), mask)
    # what the light behind adds: far more than the dim light in front alone
    opaque = replace(scene, objects=[Object(scene.objects[0].mesh,
                                            replace(LAMP_SHADE, translucency=0.0))])
    alone = renderer.render(opaque, mode="phong")[..., :3].astype(int)
    through = renderer.render(scene, mode="phong")[..., :3].astype(int)
    assert (through - alone)[hits.smooth_interior()].sum(-1).mean() > 60


def test_the_transmitted_highlight_follows_rayshades_angle(renderer):
    """Only the highlight: stexp 40 and no diffuse transmission, the light behind the quad
    where the view ray's mirror image turned back through the surface points at it."""
    shade = replace(LAMP_SHADE, translucent=(0.0, 0.0, 0.0), stexp=40.0, ambient=(0, 0, 0))
    scene = quad_scene(mode="phong", lights=[Light.point((0.3, -2.4, -2.2))])   # the eye, mirrored
    scene.objects[0] = Object(scene.objects[0].mesh, shade)
    hits = hits_for(scene)
    image = renderer.render(scene)
    expected = expected_pixels(scene, hits, "phong")
    assert_matches(image, expected, hits.smooth_interior())
    assert expected.max() > 150 and (expected.max(-1) < 20).sum() > 100   # a spot, no wash


def lantern(size: int = 96) -> Scene:
    """A translucent sheet with a ball above it and a block under it, lit from below: the
    block's shadow falls on the sheet's light, the ball is in the sheet's shadow."""
    sheet = polygon(np.array([[-3.0, -3.0, 0.0], [3.0, -3.0, 0.0], [3.0, 3.0, 0.0],
                              [-3.0, 3.0, 0.0]]))
    from wgshade.geometry.primitives import icosphere

    return Scene(objects=[Object(icosphere(2, 0.6, (0.5, 0.5, 0.8)), BALL),
                          Object(sheet, LAMP_SHADE),
                          Object(box(np.array([-1.2, -0.8, -0.9]), np.array([-0.4, 0.2, -0.5])),
                                 BALL)],
                 lights=[Light.point((-0.5, -0.2, -2.5), (0.9, 0.85, 0.8)),
                         Light.directional((0.4, -0.6, 1.0), (0.25, 0.25, 0.3))],
                 camera=Camera(eye=(0.5, -6.0, 4.5), look=(0.0, 0.0, 0.0), fov=50.0,
                               width=size, height=size * 3 // 4))


def test_shadows_fall_on_the_light_that_comes_through(renderer):
    scene = lantern()
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep, visibility = traced_reference(scene)
    assert np.abs(traced - expected.astype(int))[keep].max() <= 1
    # the block's shadow on the sheet, seen from above: the light below hidden there
    hidden_below = keep & (visibility[0] == 0)
    assert hidden_below.sum() > 100
    raster = renderer.render(scene, mode="phong")[..., :3].astype(int)
    assert np.abs(raster - traced)[hidden_below].max() > 40


def test_translucency_matches_rayshades_own_picture(renderer):
    """tests/rayshade/translu.png: Rayshade 4.0's picture of translu.ray (ray -S 1 -j), a
    translucent sheet over a block, lit from below. (Its one light and its sheet's black
    ambient keep clear of Rayshade's scaling by K of all the light summed so far.)"""
    traced, rayshade = traced_like_rayshade(renderer, "translu")
    smooth = smooth_pixels(rayshade, 12)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert smooth.mean() > 0.6
    assert off[smooth].max() <= 1, off[smooth].max()
