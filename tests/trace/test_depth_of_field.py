"""Rayshade's depth of field (viewing.c, focus_blur_ray) in the trace mode: each sample's rays
leave from a cell of the lens square, `aperture` each way from the eye, towards where the
pixel's pinhole ray is `focaldist` long. What lies at the focal distance stays sharp; what lies
elsewhere blurs over the circle of confusion that the lens's geometry predicts."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning

SCENE = """eyep 0 -10 0  lookp 0 0 0  up 0 0 1  fov 30  screen 160 120
light 1 directional 0 -1 0
background 0 0 0
surface white ambient 1 1 1 diffuse 0 0 0 specular 0 0 0
sphere white 1 {x} {y} 0
"""


def _picture(renderer, aperture: float, focaldist: float, y: float, samples: int = 6
             ) -> np.ndarray:
    text = SCENE.format(x=0.0, y=y) + (f"aperture {aperture}\nfocaldist {focaldist}\n"
                                       if aperture else "") + f"sample {samples}\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = parse_scene(text, "dof.ray")
    scene = replace(scene, options=replace(scene.options, jitter=False))
    return renderer.render(scene, mode="trace")[..., 0].astype(float)


def test_what_lies_at_the_focal_distance_stays_sharp(renderer):
    """A white sphere, its silhouette 10 units off, focused there: the picture is the
    pinhole's (within a level but at a few rim pixels); focused 4 units nearer, the rim
    spreads."""
    pinhole = _picture(renderer, 0.0, 10.0, 0.0)
    focused = _picture(renderer, 0.3, math.sqrt(10.0 ** 2 - 1.0), 0.0)
    off = np.abs(focused - pinhole)
    assert (off > 1).mean() < 0.01 and (off > 24).sum() <= 4, ((off > 1).sum(), off.max())
    blurred = _picture(renderer, 0.3, 6.0, 0.0)
    assert (np.abs(blurred - pinhole) > 24).sum() > 200


def test_an_out_of_focus_rim_spreads_over_the_circle_of_confusion(renderer):
    """The sphere 14 units off, focused at 8: a point of its rim is seen through the lens
    square over 2 a |d - f| / d of the focal plane, a / (f tan(fov / 2)) of the picture's
    half-width each way: the rim's ramp along the middle row, from the first pixel above 2%
    to the last below 98%, is that wide within two pixels (the sphere's own curvature and
    the samples' steps)."""
    aperture, focal, depth = 0.4, 8.0, 14.0
    row = _picture(renderer, aperture, focal, depth - 10.0, samples=8)[60]
    pinhole_row = _picture(renderer, 0.0, focal, depth - 10.0)[60]
    assert pinhole_row.max() == 255.0
    ramp = np.flatnonzero((row > 0.02 * 255) & (row < 0.98 * 255))
    left = ramp[ramp < 80]
    width_world = 2.0 * aperture * abs(depth - focal) / depth   # at the focal plane
    pixels = width_world / (2.0 * focal * math.tan(math.radians(15.0))) * 160
    assert abs(len(left) - pixels) <= 2.0, (len(left), pixels)


def test_one_sample_is_in_focus_and_said(renderer):
    """With one sample a pixel there is no lens to sample: the picture is the pinhole's, and
    the file is told so; the raster modes draw no depth of field either."""
    text = SCENE.format(x=0.0, y=0.0) + "aperture 0.5\nfocaldist 5\n"
    with pytest.warns(SceneFileWarning, match="depth of field"):
        scene = parse_scene(text, "dof.ray", mode="trace")
    pinhole = replace(scene, camera=replace(scene.camera, aperture=0.0))
    assert np.array_equal(renderer.render(scene, mode="trace"),
                          renderer.render(pinhole, mode="trace"))


@pytest.mark.parametrize("statement, message", [("aperture -1", "aperture must be >= 0"),
                                                ("focaldist 0", "focaldist must be above 0")])
def test_a_bad_lens_names_its_line(statement, message):
    with pytest.raises(Exception, match=rf"lens.ray:2:\d+: {message}"):
        parse_scene(f"sphere 1 0 0 0\n{statement}\n", "lens.ray")
