"""Rayshade's atmospheric effects (atmosphere.c, fog.c, mist.c, fogdeck.c): the air's index of
refraction and the effects applied to the colour each ray in air brings back, over its length.
The numpy twins of the effects are wgshade.model.atmosphere's, the WGSL ones atmosphere.wgsl's."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

import numpy as np

from wgshade.scene.errors import RGB, InputError, Vec3, _vec3

# Rayshade's FAR_AWAY (vector.h): how far a ray that meets nothing travels.
FAR_AWAY = 1e14
# The effects one scene may have (atmosphere.wgsl reads this many).
MAX_EFFECTS = 4
# Each effect's floats on the device: its kind and three numbers, colour, trans, a vector.
EFFECT_FLOATS = 16
EFFECT_KINDS = {"fog": 0, "mist": 1, "fogdeck": 2}


def _transmissivity(value: object) -> RGB:
    trans = _vec3(value, "an effect's transmissivity")
    if min(trans) < 0.0:
        raise InputError(f"transmissivity must be >= 0, got {trans}")
    return trans


@dataclass(frozen=True)
class Fog:
    """Colour blended towards `colour` by exp(ln(1/2) distance / trans) per channel: trans is
    the distance at which half the light is left."""

    colour: RGB
    trans: RGB

    def __post_init__(self) -> None:
        object.__setattr__(self, "colour", _vec3(self.colour, "fog colour"))
        object.__setattr__(self, "trans", _transmissivity(self.trans))


@dataclass(frozen=True)
class Mist:
    """Fog whose density falls off with height: exp(zero - z / scale) at height z, integrated
    along the ray."""

    colour: RGB
    trans: RGB
    zero: float
    scale: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "colour", _vec3(self.colour, "mist colour"))
        object.__setattr__(self, "trans", _transmissivity(self.trans))
        if not self.scale != 0.0:
            raise InputError("mist's scale must not be 0")


@dataclass(frozen=True)
class Fogdeck:
    """Fog above the plane z = `altitude`, over the part of the ray beyond it, its
    transmissivity divided by offset + chaos_scale x PAChaos(point where the ray meets the
    plane, scaled per axis by `scale`, `octaves`)."""

    altitude: float
    offset: float
    scale: Vec3
    chaos_scale: float
    octaves: int
    colour: RGB
    trans: RGB

    def __post_init__(self) -> None:
        object.__setattr__(self, "scale", _vec3(self.scale, "fogdeck scale"))
        object.__setattr__(self, "colour", _vec3(self.colour, "fogdeck colour"))
        object.__setattr__(self, "trans", _transmissivity(self.trans))
        if not 0 <= self.octaves <= 16:
            raise InputError(f"fogdeck octaves must be 0 to 16, got {self.octaves}")


Effect = Union[Fog, Mist, Fogdeck]


@dataclass(frozen=True)
class Atmosphere:
    """The scene's air: its index of refraction (where a ray is outside every solid) and its
    effects in the file's order; `applied`, the order they act on a ray's colour: last first,
    as Rayshade's parser prepends each to its list."""

    effects: tuple[Effect, ...] = ()
    index: float = 1.0
    applied: tuple[Effect, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "effects", tuple(self.effects))
        if not self.index > 0.0:
            raise InputError(f"the air's index of refraction must be above 0, got {self.index}")
        if len(self.effects) > MAX_EFFECTS:
            raise InputError(f"at most {MAX_EFFECTS} atmospheric effects, got "
                             f"{len(self.effects)}")
        for effect in self.effects:
            if not isinstance(effect, (Fog, Mist, Fogdeck)):
                raise InputError(f"an atmospheric effect is a Fog, Mist or Fogdeck, got "
                                 f"{type(effect).__name__}")
        object.__setattr__(self, "applied", self.effects[::-1])

    def packed(self) -> np.ndarray:
        """The effects for atmosphere.wgsl: EFFECT_FLOATS each, MAX_EFFECTS of them (the
        unused ones zero): (kind, three numbers), (colour, octaves), (trans, 0), (scale, 0)."""
        table = np.zeros((MAX_EFFECTS, EFFECT_FLOATS), np.float32)
        for row, effect in zip(table, self.applied):
            if isinstance(effect, Fog):
                head, scale, octaves = (EFFECT_KINDS["fog"], 0, 0, 0), (0, 0, 0), 0
            elif isinstance(effect, Mist):
                head = (EFFECT_KINDS["mist"], effect.zero, 1.0 / effect.scale, 0)
                scale, octaves = (0, 0, 0), 0
            else:
                head = (EFFECT_KINDS["fogdeck"], effect.altitude, effect.offset,
                        effect.chaos_scale)
                scale, octaves = effect.scale, effect.octaves
            row[:] = (*head, *effect.colour, octaves, *effect.trans, 0, *scale, 0)
        return table
