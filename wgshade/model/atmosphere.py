"""Numpy twins of Rayshade's atmospheric effects (atmosphere.wgsl's): what each does to the
colour a ray brings back from `distance` along it (FAR_AWAY where it meets nothing)."""

from __future__ import annotations

import numpy as np

from wgshade.model.noise import noise3
from wgshade.scene.atmosphere import Atmosphere, Effect, Fog, Fogdeck, Mist

EPSILON = 1e-5
LN_HALF = -0.69314718


def exp_atten(distance: np.ndarray, trans: np.ndarray) -> np.ndarray:
    """Rayshade's ExpAtten: exp(ln(1/2) distance / trans), 0 where trans is below EPSILON or
    the exponent below -10."""
    distance, trans = np.broadcast_arrays(np.asarray(distance, np.float64),
                                          np.asarray(trans, np.float64))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        exponent = LN_HALF * distance / np.where(trans < EPSILON, 1.0, trans)
        return np.where((trans < EPSILON) | ~(exponent >= -10.0), 0.0, np.exp(exponent))


def pa_chaos(points: np.ndarray, octaves: int) -> np.ndarray:
    """Rayshade's PAChaos: sum over octaves of |Noise3(2^k p)| / 2^k."""
    points = np.asarray(points, np.float64)
    return sum((np.abs(noise3(points * 2.0 ** k)) * 0.5 ** k for k in range(octaves)),
               np.zeros(points.shape[:-1]))


def blend(colour: np.ndarray, towards: tuple[float, ...], atten: np.ndarray) -> np.ndarray:
    return atten * colour + (1.0 - atten) * np.asarray(towards)


def apply_effect(effect: Effect, colour: np.ndarray, origin: np.ndarray, direction: np.ndarray,
                 distance: np.ndarray) -> np.ndarray:
    """One effect on the colours (..., 3) of rays from `origin` along unit `direction` that
    end `distance` along them (...)."""
    origin, direction = np.asarray(origin, np.float64), np.asarray(direction, np.float64)
    distance = np.asarray(distance, np.float64)[..., None]
    end = origin + distance * direction
    if isinstance(effect, Fog):
        return blend(colour, effect.colour, exp_atten(distance, effect.trans))
    if isinstance(effect, Mist):
        scale = 1.0 / effect.scale
        rise = scale * (end[..., 2:] - origin[..., 2:])
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            low = np.exp(effect.zero - origin[..., 2:] * scale)
            high = np.exp(effect.zero - end[..., 2:] * scale)
            density = np.where(np.abs(rise) > EPSILON, (low - high) / rise, high)
            travelled = np.nan_to_num(distance * density, nan=np.inf)
        return blend(colour, effect.colour, exp_atten(travelled, effect.trans))
    assert isinstance(effect, Fogdeck)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = (effect.altitude - origin[..., 2:]) / direction[..., 2:]
    meets = (np.abs(direction[..., 2:]) >= EPSILON) & (reach >= EPSILON) & (reach <= distance)
    reach = np.where(meets, reach, 0.0)
    at = (origin + reach * direction) * np.asarray(effect.scale)
    density = effect.offset + effect.chaos_scale * pa_chaos(at, effect.octaves)[..., None]
    with np.errstate(divide="ignore"):
        trans = np.where(density < EPSILON, np.inf, np.asarray(effect.trans) / density)
    fogged = blend(colour, effect.colour, exp_atten(distance - reach, trans))
    return np.where(meets, fogged, colour)


def atmospherics(atmosphere: Atmosphere, colour: np.ndarray, origin: np.ndarray,
                 direction: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """Every effect of the atmosphere, in its order, on the rays' colours."""
    colour = np.asarray(colour, np.float64)
    for effect in atmosphere.applied:
        colour = apply_effect(effect, colour, origin, direction, distance)
    return colour
