"""The notes' five brass surfaces (the same blocks stand verbatim in scenes/brass.ray)."""

from __future__ import annotations

from wgshade.scene import Material

_BRASS_AMBIENT = (0.17, 0.10, 0.01)
_BRASS_DIFFUSE = (0.45, 0.29, 0.04)

BRASS: dict[str, Material] = {
    "abrass": Material(_BRASS_AMBIENT, _BRASS_DIFFUSE, (0.9, 0.9, 0.2), 35.0, 0.1, "abrass"),
    "bbrass": Material(_BRASS_AMBIENT, _BRASS_DIFFUSE, (0.9, 0.9, 0.2), 35.0, 0.4, "bbrass"),
    "cbrass": Material(_BRASS_AMBIENT, _BRASS_DIFFUSE, (0.9, 0.9, 0.9), 35.0, 0.1, "cbrass"),
    "dbrass": Material(_BRASS_AMBIENT, _BRASS_DIFFUSE, (0.3, 0.3, 0.3), 10.0, 0.0, "dbrass"),
    "ebrass": Material(_BRASS_AMBIENT, _BRASS_DIFFUSE, (0.1, 0.1, 0.1), 2.0, 0.0, "ebrass"),
}

# The notes' captions for each surface.
BRASS_CAPTIONS: dict[str, str] = {
    "abrass": "large specpower, higher reflection, yellow specular",
    "bbrass": "large specpower, low reflection, yellow specular",
    "cbrass": "large specpower, low reflection, white specular",
    "dbrass": "large specpower, no reflection, white specular",
    "ebrass": "small specpower, no reflection, white specular",
}
