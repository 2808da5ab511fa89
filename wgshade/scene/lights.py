"""Lights: point, directional and spot, coloured, with the notes' attenuation."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from wgshade.scene.errors import RGB, InputError, Vec3, _vec3

# The notes' three attenuation curves: (c1, c2, c3) in fatt = min(1/(c1 + c2 d + c3 d^2), 1).
ATTENUATION_PRESETS: dict[str, Vec3] = {
    "inverse-square": (0.0, 0.0, 1.0),
    "soft": (0.25, 0.25, 0.5),
    "inverse": (0.0, 1.0, 0.0),
    "none": (1.0, 0.0, 0.0),
}


@dataclass
class Light:
    """A point light (`position`) or a light at infinity (`direction`, pointing towards the light).

    A spot light is a point light with `spot_direction` (unit, the way it shines): Rayshade's
    spot, whose light falls off as cos^spot_power of the angle off that axis, is 0 behind it,
    and with a `spot_cone` (inner, outer degrees) also fades smoothly from the inner angle to
    nothing at the outer. `shadows` False: Rayshade's `noshadow` (the light casts none).
    `radius` above 0: Rayshade's extended light, a point light lit from its centre whose
    shadows the trace mode samples over a square `radius` each way across the way to it (a
    cell of it a sample, as Rayshade's extended.c: soft with several samples a pixel).
    `cell` (two edge vectors): a light of Rayshade's area light, which the trace mode's
    samples move over its parallelogram about `position` (where lightdef.c jitters it).
    """

    colour: RGB = (1.0, 1.0, 1.0)
    position: Vec3 | None = None
    direction: Vec3 | None = None
    attenuation: Vec3 = (1.0, 0.0, 0.0)
    spot_direction: Vec3 | None = None
    spot_power: float = 1.0
    spot_cone: tuple[float, float] | None = None
    shadows: bool = True
    radius: float = 0.0
    cell: tuple[Vec3, Vec3] | None = None

    def __post_init__(self) -> None:
        if (self.position is None) == (self.direction is None):
            raise InputError("a light needs exactly one of position (point) or direction")
        if not (math.isfinite(self.radius) and self.radius >= 0.0):
            raise InputError(f"an extended light's radius must be a number >= 0, got "
                             f"{self.radius!r}")
        if (self.radius > 0.0 or self.cell is not None) and self.position is None:
            raise InputError("an extended or area light needs a position")
        if self.cell is not None:
            self.cell = (_vec3(self.cell[0], "area light edge"),
                         _vec3(self.cell[1], "area light edge"))
        self.colour = _vec3(self.colour, "light colour")
        self.attenuation = _vec3(self.attenuation, "light attenuation")
        if self.spot_direction is not None:
            if self.position is None:
                raise InputError("a spot light needs a position")
            axis = np.asarray(_vec3(self.spot_direction, "spot direction"))
            if np.linalg.norm(axis) == 0.0:
                raise InputError("a spot light's target must differ from its position")
            self.spot_direction = _vec3(axis / np.linalg.norm(axis), "spot direction")
            # (a negative power brightens away from the axis, as Rayshade's spot.c has it)
            if not math.isfinite(self.spot_power):
                raise InputError(f"a spot light's power must be a finite number, got "
                                 f"{self.spot_power!r}")
            if self.spot_cone is not None:
                inner, outer = (float(angle) for angle in self.spot_cone)
                if not 0.0 <= inner <= outer <= 180.0:
                    raise InputError(f"a spot light's cone needs 0 <= inner <= outer <= 180 "
                                     f"degrees, got {inner:g} and {outer:g}")
                self.spot_cone = (inner, outer)
        if self.position is not None:
            self.position = _vec3(self.position, "light position")
        if self.direction is not None:
            direction = np.asarray(_vec3(self.direction, "light direction"))
            length = float(np.linalg.norm(direction))
            if length == 0.0:
                raise InputError("a directional light needs a non-zero direction")
            self.direction = _vec3(direction / length, "light direction")

    def at_sample(self, point: tuple[float, float]) -> Light:
        """The light as the sample at `point` of the unit square (-1 to 1 each way) sees it:
        an area light's cell light moved to that point of its cell; any other as it is."""
        if self.cell is None or self.position is None:
            return self
        offset = 0.5 * point[0] * np.asarray(self.cell[0]) + 0.5 * point[1] * np.asarray(
            self.cell[1])
        return replace(self, position=tuple(np.add(self.position, offset).tolist()))

    @classmethod
    def point(cls, position: Vec3, colour: RGB = (1.0, 1.0, 1.0),
              attenuation: Vec3 | str = (1.0, 0.0, 0.0)) -> Light:
        if isinstance(attenuation, str):
            if attenuation not in ATTENUATION_PRESETS:
                raise InputError(f"unknown attenuation preset {attenuation!r}; "
                                 f"choose one of {', '.join(ATTENUATION_PRESETS)}")
            attenuation = ATTENUATION_PRESETS[attenuation]
        return cls(colour=colour, position=position, attenuation=attenuation)

    @classmethod
    def directional(cls, direction: Vec3, colour: RGB = (1.0, 1.0, 1.0)) -> Light:
        return cls(colour=colour, direction=direction)

    @classmethod
    def spot(cls, position: Vec3, target: Vec3, colour: RGB = (1.0, 1.0, 1.0),
             power: float = 1.0, cone: tuple[float, float] | None = None,
             attenuation: Vec3 | str = (1.0, 0.0, 0.0)) -> Light:
        """Rayshade's `light I spot POSITION TARGET power [inner outer]`."""
        light = cls.point(position, colour, attenuation)
        return replace(light, spot_direction=tuple(np.subtract(target, position)),
                       spot_power=power, spot_cone=cone)

    @property
    def is_point(self) -> bool:
        return self.position is not None
