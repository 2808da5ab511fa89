"""Scenes that reproduce the notes' figures, built in Python."""

from __future__ import annotations

import numpy as np

from wgshade.geometry import icosphere
from wgshade.materials import BRASS
from wgshade.scene import Camera, Light, Material, Mesh, Object, RenderOptions, Scene

MODE_TITLES = {
    "wireframe": "Wire Frame",
    "flat": "Constant Shading",
    "gouraud": "Gouraud Shading",
    "phong": "Phong Shading",
}


def four_modes_scene(size: int = 320) -> Scene:
    """A coarse sphere, so that facets and Mach bands show, lit by a point and a distant light."""
    return Scene(
        objects=[Object(icosphere(2), BRASS["cbrass"])],
        lights=[Light.point((4.0, -6.0, 5.0)), Light.directional((-1.0, -0.5, 0.3), (0.25,) * 3)],
        camera=Camera(eye=(0.0, -5.0, 0.8), look=(0.0, 0.0, 0.0), fov=30.0,
                      width=size, height=size),
    )


def brass_scene(surface: str, size: int = 240) -> Scene:
    """One of the notes' brass surfaces on a fine sphere."""
    return Scene(
        objects=[Object(icosphere(5), BRASS[surface])],
        lights=[Light.point((5.0, -8.0, 6.0))],
        camera=Camera(eye=(0.0, -5.0, 0.0), fov=30.0, width=size, height=size),
    )


P0_VIEW = np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0)
P0_LIGHT = (-1.0, 1.0, 0.0)


def p0_triangle() -> Mesh:
    """The notes' example: v 0 0 0 / n 0 1 0 / v -1 0 1 / n 1 1 1 / v 1 0 1 / n 1 1 1 / t 0 1 2."""
    return Mesh(vertices=np.array([[0.0, 0.0, 0.0], [-1.0, 0.0, 1.0], [1.0, 0.0, 1.0]]),
                faces=np.array([[0, 1, 2]]),
                normals=np.array([[0.0, 1.0, 0.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]]),
                name="P0 triangle")


def p0_triangle_scene(size: int = 256) -> Scene:
    """L = (-1, 1, 0) and V = (1, 1, 0), both at infinity: H = (0, 1, 0) equals N only at P0."""
    look = np.array([0.0, 0.0, 0.55])
    return Scene(
        objects=[Object(p0_triangle(), Material(ambient=(0.05, 0.05, 0.05),
                                                diffuse=(0.2, 0.2, 0.3),
                                                specular=(0.6, 0.6, 0.6), specpow=20.0))],
        lights=[Light.directional(P0_LIGHT)],
        camera=Camera(eye=tuple(look + 4.0 * P0_VIEW), look=tuple(look), up=(0.0, 0.0, 1.0),
                      fov=38.0, width=size, height=size),
        options=RenderOptions(viewer="infinite"),
    )


NORMALISE_TITLES = {
    "saturate": "saturate each channel",
    "clamp": "clamp each light at 1/m",
    "max": "divide by the largest channel",
    "frame": "divide the picture by its peak",
}


def overexposed_scene(size: int = 240) -> Scene:
    """Three coloured lights whose sum overexposes a white sphere."""
    return Scene(
        objects=[Object(icosphere(5), Material(ambient=(0.05,) * 3, diffuse=(0.8,) * 3,
                                               specular=(0.6,) * 3, specpow=25.0))],
        lights=[Light.point((3.0, -5.0, 4.0), (1.4, 0.5, 0.3)),
                Light.point((-3.0, -5.0, 2.0), (0.3, 1.3, 0.5)),
                Light.point((0.0, -5.0, -3.0), (0.4, 0.5, 1.5))],
        camera=Camera(eye=(0.0, -5.0, 0.0), fov=30.0, width=size, height=size),
    )
