"""Titles the notes give their figures' panels."""

from __future__ import annotations

MODE_TITLES = {
    "wireframe": "Wire Frame",
    "flat": "Constant Shading",
    "gouraud": "Gouraud Shading",
    "phong": "Phong Shading",
    "trace": "Ray Traced",
}

NORMALISE_TITLES = {
    "saturate": "saturate each channel",
    "clamp": "clamp each light at 1/m",
    "max": "divide by the largest channel",
    "frame": "divide the picture by its peak",
}
