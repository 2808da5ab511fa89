"""How to render: the shading modes, models and normalisations, and RenderOptions."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from wgshade.scene.errors import RGB, InputError, _vec3

ShadingMode = Literal["wireframe", "flat", "gouraud", "phong", "trace"]
SpecularModel = Literal["phong", "blinn"]
PowerModel = Literal["exact", "approx", "table"]
Interpolation = Literal["perspective", "screen", "scanline"]
NormaliseMode = Literal["saturate", "clamp", "max", "frame", "sequence"]

SHADING_MODES: tuple[str, ...] = ("wireframe", "flat", "gouraud", "phong", "trace")
# The raster modes: the notes' four (the trace mode adds rays to Phong's surface).
RASTER_MODES: tuple[str, ...] = ("wireframe", "flat", "gouraud", "phong")
SPECULAR_MODELS: tuple[str, ...] = ("phong", "blinn")
POWER_MODELS: tuple[str, ...] = ("exact", "approx", "table")
# The empirical model of the notes' middle slides, or their first slides' physics: a
# microfacet (Cook-Torrance) surface, with the exact Fresnel equation or Schlick's.
ILLUMINATION_MODELS: tuple[str, ...] = ("empirical", "physical")
FRESNEL_MODELS: tuple[str, ...] = ("exact", "schlick")
# A surface given no index (1, air's) reflects, in the physical model, as glass and most
# plastics do.
PHYSICAL_DEFAULT_INDEX = 1.5
INTERPOLATIONS: tuple[str, ...] = ("perspective", "screen", "scanline")
NORMALISE_MODES: tuple[str, ...] = ("saturate", "clamp", "max", "frame", "sequence")


# Radiosity's cuts of every patch into elements a user can choose (1: the patches themselves).
RADIOSITY_ELEMENT_CUTS = (1, 2, 4)


def check_radiosity(residual: float, elements: int | None) -> None:
    """A radiosity solve's residual (0 to 1) and elements a side (None: adaptive)."""
    if not (math.isfinite(residual) and 0.0 < residual < 1.0):
        raise InputError(f"radiosity residual must be between 0 and 1, got {residual!r}")
    if elements is not None and elements not in RADIOSITY_ELEMENT_CUTS:
        raise InputError(f"radiosity elements must be one of "
                         f"{', '.join(map(str, RADIOSITY_ELEMENT_CUTS))} a side, got "
                         f"{elements!r}")


@dataclass
class RenderOptions:
    """How to shade: every choice the notes offer, with the defaults a user expects."""

    mode: ShadingMode = "phong"
    specular: SpecularModel = "phong"
    power: PowerModel = "exact"
    model: str = "empirical"
    fresnel: str = "exact"
    viewer: Literal["local", "infinite"] = "local"
    interpolation: Interpolation = "perspective"
    normalise: NormaliseMode = "saturate"
    gamma: float = 1.0
    all_edges: bool = False
    wire_colour: RGB = (1.0, 1.0, 1.0)
    line_width: float = 1.5
    # the trace mode: Rayshade's ray tree, at most `maxdepth` reflections deep, a ray spawned
    # only where its share of the pixel exceeds `cutoff` in some channel (its defaults)
    maxdepth: int = 5
    cutoff: RGB = (0.002, 0.002, 0.002)
    # samples x samples per pixel, averaged (Rayshade's -S / `sample N [jitter|nojitter]`):
    # stratified over the pixel, each jittered within its cell by a fixed seed, or centred
    samples: int = 1
    jitter: bool = True
    # Radiosity (wgshade/radiosity/solver.py): diffuse interreflection solved for the scene, in
    # patches of about `patch_size` (None: 1/12 of the scene's diagonal), until the unshot
    # energy is under `residual` of what the emitters and lights put in. Each patch is cut
    # into 2 x 2 elements, and 4 x 4 where the solution bends, or into `elements` x
    # `elements` (RADIOSITY_ELEMENT_CUTS) everywhere.
    radiosity: bool = False
    patch_size: float | None = None
    residual: float = 1e-3
    elements: int | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.maxdepth, (int, np.integer)) or not 0 <= self.maxdepth <= 30:
            raise InputError(f"maxdepth must be a whole number from 0 to 30, got "
                             f"{self.maxdepth!r}")
        self.cutoff = _vec3(self.cutoff, "cutoff")
        if not isinstance(self.samples, (int, np.integer)) or not 1 <= self.samples <= 16:
            raise InputError(f"samples must be a whole number from 1 to 16, got "
                             f"{self.samples!r}")
        for value, allowed, what in (
            (self.mode, SHADING_MODES, "shading mode"),
            (self.specular, SPECULAR_MODELS, "specular model"),
            (self.power, POWER_MODELS, "power model"),
            (self.model, ILLUMINATION_MODELS, "illumination model"),
            (self.fresnel, FRESNEL_MODELS, "Fresnel model"),
            (self.viewer, ("local", "infinite"), "viewer"),
            (self.interpolation, INTERPOLATIONS, "interpolation"),
            (self.normalise, NORMALISE_MODES, "normalise mode"),
        ):
            if value not in allowed:
                raise InputError(f"unknown {what} {value!r}; choose one of {', '.join(allowed)}")
        if not (math.isfinite(self.gamma) and self.gamma > 0):
            raise InputError(f"gamma must be a finite number > 0, got {self.gamma!r}")
        if not (math.isfinite(self.line_width) and self.line_width > 0):
            raise InputError(f"line width must be > 0, got {self.line_width!r}")
        self.wire_colour = _vec3(self.wire_colour, "wire colour")
        if self.patch_size is not None and not (math.isfinite(self.patch_size)
                                                and self.patch_size > 0.0):
            raise InputError(f"patch size must be a number above 0, got {self.patch_size!r}")
        check_radiosity(self.residual, self.elements)
        if self.radiosity and self.mode == "wireframe":
            raise InputError("radiosity is shown in flat, gouraud, phong or trace shading, "
                             "not the wire frame")
