"""Phong shading through Rayshade's atmosphere: each pixel's colour without it, fogged by an
independent numpy computation (wgshade/model/atmosphere.py) over the eye's ray to the pixel's
point (a numpy ray cast of the tessellated scene) or, for the background, at FAR_AWAY."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from reference import raycast

from wgshade.formats.rayfile import parse_scene
from wgshade.model.atmosphere import atmospherics
from wgshade.scene.atmosphere import FAR_AWAY

SCENE = """eyep 1.5 -10 4  lookp 0 2 0.9  up 0 0 1  fov 45  screen 96 80
background 0.25 0.3 0.45
light 0.9 0.85 0.8 point 3 -4 7 noshadow
light 0.12 ambient
surface floor ambient 0.3 0.3 0.3 diffuse 0.6 0.6 0.55
surface red ambient 0.3 0.1 0.1 diffuse 0.7 0.2 0.15 specular 0.3 0.3 0.3 specpow 20
polygon floor -8 -6 0  8 -6 0  8 30 0  -8 30 0
sphere red 1 -1 1.5 1
box red -2.5 4 0  -1.5 9 2.5
atmosphere fog 0.8 0.8 0.85  14 18 24  mist 0.7 0.75 0.8  2 3 4  0 1.2
"""


def test_phong_fogs_each_pixel_over_the_eyes_ray(renderer):
    scene = parse_scene(SCENE, "fog.ray", mode="phong")
    clear = renderer.render(replace(scene, atmosphere=None), mode="phong")[..., :3] / 255.0
    fogged = renderer.render(scene, mode="phong")[..., :3].astype(int)
    vertices = np.concatenate([obj.mesh.vertices for obj in scene.objects])
    starts = np.cumsum([0] + [len(obj.mesh.vertices) for obj in scene.objects])[:-1]
    faces = np.concatenate([obj.mesh.faces + start
                            for obj, start in zip(scene.objects, starts)])
    hits = raycast(scene.camera, vertices, faces)
    origin, directions = scene.camera.pixel_rays()
    distance = np.where(hits.face >= 0,
                        np.linalg.norm(hits.points - origin, axis=-1), FAR_AWAY)
    expected = atmospherics(scene.atmosphere, clear, origin, directions, distance)
    # (away from silhouettes: the interiors of what is drawn, and open background)
    background = hits.face < 0
    padded = np.pad(background, 1, constant_values=True)
    open_background = background & np.all([padded[1 + dy:81 + dy, 1 + dx:97 + dx]
                                           for dy in (-1, 0, 1) for dx in (-1, 0, 1)], axis=0)
    keep = (hits.face >= 0) & hits.smooth_interior(1) | open_background
    difference = np.abs(fogged - np.round(255.0 * np.clip(expected, 0.0, 1.0)))[keep].max(-1)
    assert keep.mean() > 0.8
    assert np.percentile(difference, 99) <= 1, difference.max()
    assert (difference > 2).mean() < 0.002
