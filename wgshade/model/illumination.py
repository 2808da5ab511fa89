"""The notes' illumination model in numpy: the reference that the tests trust.

Its twin is wgsl/model/illumination.wgsl; the two must say the same thing, line for line:

    I = Ia*Ka*Ca + sum_i fatt_i * Ip_i * [Kd*Cd*max(N.L, 0) + Ks*Cs*spec_i]

with spec = (R.V)^n (Phong) or (N.H)^n (Blinn), zero where N.L <= 0 or the cosine <= 0,
and fatt = min(1 / (c1 + c2*d + c3*d^2), 1) for point lights, 1 for lights at infinity.
N is the unit surface normal, L the unit vector from the point to the light, V the unit
vector from the point to the eye, R = 2(N.L)N - L and H = (L + V)/|L + V|.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material

# Below this a length is taken as zero: the vector is then left at zero, never NaN.
TINY = 1e-20
# Entries of the look-up table of `power table` (the notes' "table look up" for cos^n): cos
# sampled evenly over 0..1 and interpolated linearly, whose error is at most
# n (n - 1) / (8 (POWER_TABLE_SIZE - 1)^2): under half a level for n <= 260.
POWER_TABLE_SIZE = 2048
TABLE_COSINES = np.linspace(0.0, 1.0, POWER_TABLE_SIZE)


def normalise(vectors: np.ndarray) -> np.ndarray:
    """Unit vectors along the last axis; a zero vector stays zero."""
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return np.where(length > TINY, vectors / np.maximum(length, TINY), 0.0)


def cos_power(cosine: np.ndarray, n: float, power: str = "exact") -> np.ndarray:
    """cos^n, Schlick's rational stand-in cos / (n - n*cos + cos) ("approx"), or cos^n
    interpolated in a table of POWER_TABLE_SIZE entries ("table"); zero where cos <= 0."""
    c = np.asarray(cosine, dtype=np.float64)
    positive = c > 0.0
    safe = np.where(positive, c, 1.0)
    if power == "exact":
        value = safe ** n
    elif power == "table":
        value = np.interp(safe, TABLE_COSINES, power_table([n])[0])
    else:
        value = safe / (n - n * safe + safe)
    return np.where(positive, value, 0.0)


def power_table(powers: Sequence[float]) -> np.ndarray:
    """cos^n at TABLE_COSINES for each specular power n, a row each (float32)."""
    rows = TABLE_COSINES[None, :] ** np.asarray(powers, np.float64)[:, None]
    rows[:, 0] = 0.0   # cos <= 0 has no highlight, as cos_power says
    return rows.astype(np.float32)


def attenuation(distance: np.ndarray, coefficients: Sequence[float]) -> np.ndarray:
    """fatt = min(1 / (c1 + c2 d + c3 d^2), 1); a denominator <= 0 counts as no attenuation."""
    c1, c2, c3 = coefficients
    denominator = c1 + c2 * distance + c3 * distance * distance
    return np.where(denominator > 1.0, 1.0 / np.maximum(denominator, 1.0), 1.0)


def view_vectors(points: np.ndarray, camera: Camera, viewer: str = "local") -> np.ndarray:
    """V per point for a local viewer, or the one direction towards the eye for one at infinity."""
    if viewer == "infinite":
        direction = normalise(np.subtract(camera.eye, camera.look))
        return np.broadcast_to(direction, points.shape)
    return normalise(np.asarray(camera.eye) - points)


def light_vector(points: np.ndarray, light: Light) -> tuple[np.ndarray, np.ndarray]:
    """(L, fatt) for each point."""
    if light.position is None:
        assert light.direction is not None
        unit = np.broadcast_to(np.asarray(light.direction, dtype=np.float64), points.shape)
        return unit, np.ones(points.shape[:-1])
    offset = np.asarray(light.position) - points
    distance = np.linalg.norm(offset, axis=-1)
    to_light = normalise(offset)
    fatt = attenuation(distance, light.attenuation)
    if light.spot_direction is not None:
        fatt = fatt * spot_factor(to_light, light)
    return to_light, fatt


def rampup(left: float, right: float, at: np.ndarray) -> np.ndarray:
    """Rayshade's rampup (spot.c): 0 below `left`, 1 above `right`, (3 - 2t) t^2 between."""
    if right == left:
        return np.where(at > right, 1.0, 0.0)
    t = np.clip((at - left) / (right - left), 0.0, 1.0)
    return (3.0 - 2.0 * t) * t * t


SPOT_CAP = 1e30   # a spot's cos^power at most (illumination.wgsl's): a negative power grows


def spot_factor(to_light: np.ndarray, light: Light) -> np.ndarray:
    """A spot light's share at each point: cos^power off its axis (0 behind it), faded by its
    cone where it has one."""
    cosine = -np.sum(to_light * np.asarray(light.spot_direction), axis=-1)
    ahead = cosine > 0.0
    with np.errstate(over="ignore"):   # (a negative power, near 90 degrees)
        factor = np.where(ahead, np.minimum(np.maximum(cosine, 1e-300) ** light.spot_power,
                                            SPOT_CAP), 0.0)
    if light.spot_cone is not None:
        inner, outer = np.radians(light.spot_cone)
        factor = factor * rampup(np.cos(outer), np.cos(inner), cosine)
    return factor


def fresnel(cosine: np.ndarray, n: Sequence[float], k: Sequence[float],
            model: str = "exact") -> np.ndarray:
    """The share (..., 3) reflected at incidence cosine by a surface of complex index n + ik
    per channel, from air: the exact equation for unpolarised light (k = 0: a dielectric's),
    or Schlick's F0 + (1 - F0)(1 - cos)^5. The exact form is written here from the
    s and p amplitudes of the complex index, independently of the shader's closed form."""
    c = np.clip(np.asarray(cosine, np.float64), 0.0, 1.0)[..., None]
    eta = np.asarray(n, np.float64) + 1j * np.asarray(k, np.float64)
    if model == "schlick":
        f0 = np.abs((eta - 1.0) / (eta + 1.0)) ** 2
        return f0 + (1.0 - f0) * (1.0 - c) ** 5
    sine2 = 1.0 - c * c
    cos_t = np.sqrt(1.0 - sine2 / (eta * eta))   # Snell's law with a complex index
    r_s = (c - eta * cos_t) / (c + eta * cos_t)
    r_p = (eta * c - cos_t) / (eta * c + cos_t)
    return 0.5 * (np.abs(r_s) ** 2 + np.abs(r_p) ** 2)


def physical_term(n_dot_l: np.ndarray, normals: np.ndarray, to_light: np.ndarray,
                  views: np.ndarray, surface_diffuse: np.ndarray, material: Material,
                  fresnel_model: str = "exact") -> np.ndarray:
    """Cook and Torrance's microfacet surface in the empirical model's units (pi f N.L):
    F(V.H) D G / (4 (N.L)(N.V)) with Beckmann's D and Cook-Torrance's G, plus Lambert's
    diffuse term times what Fresnel transmits at N.L and at N.V (none for a conductor)."""
    n, k = material.complex_index()
    halfway = normalise(to_light + views)
    n_dot_v = np.sum(normals * views, axis=-1)
    n_dot_h = np.maximum(np.sum(normals * halfway, axis=-1), 1e-6)
    v_dot_h = np.maximum(np.sum(views * halfway, axis=-1), 1e-6)
    m = material.roughness
    tan2 = (1.0 - n_dot_h ** 2) / n_dot_h ** 2
    d = np.exp(-tan2 / m ** 2) / (np.pi * m ** 2 * n_dot_h ** 4)
    g = np.minimum(1.0, np.minimum(2 * n_dot_h * n_dot_v / v_dot_h,
                                   2 * n_dot_h * n_dot_l / v_dot_h))
    specular = fresnel(v_dot_h, n, k, fresnel_model) * (
        np.pi * d * g / (4.0 * np.maximum(n_dot_v, 1e-6)))[..., None]
    transmitted = 0.0 if material.conductor is not None else \
        (1.0 - fresnel(n_dot_l, n, k, fresnel_model)) * (1.0 - fresnel(n_dot_v, n, k,
                                                                        fresnel_model))
    term = surface_diffuse * transmitted * n_dot_l[..., None] + specular
    return np.where(((n_dot_l > 0) & (n_dot_v > 0))[..., None], term, 0.0)


def transmitted_term(n_dot_l: np.ndarray, normals: np.ndarray, to_light: np.ndarray,
                     views: np.ndarray, material: Material) -> np.ndarray:
    """Rayshade's translucency (shade.c's LightRay) for a light behind the surface:
    K x translucent x (-N.L) + K x body x cos^stexp of the angle between L and the view
    ray's mirror image turned back through the surface (V.L - 2 (N.V)(N.L)); no highlight
    where stexp is below 1e-5."""
    diffuse_through, highlight_through = material.translucent_light
    through = np.sum(to_light * views, axis=-1) - 2.0 * np.sum(normals * views, axis=-1) * n_dot_l
    highlight = np.where((through > 0.0) & (material.stexp >= 1e-5),
                         np.maximum(through, 1e-300) ** material.stexp, 0.0)
    return (np.asarray(diffuse_through) * np.maximum(-n_dot_l, 0.0)[..., None]
            + np.asarray(highlight_through) * highlight[..., None])


def illuminate(points: np.ndarray, normals: np.ndarray, views: np.ndarray,
               material: Material, lights: Sequence[Light], ambient: Sequence[float],
               specular: str = "phong", power: str = "exact",
               light_limit: float | None = None,
               colours: np.ndarray | None = None,
               visibility: Sequence[np.ndarray] | None = None,
               model: str = "empirical", fresnel_model: str = "exact",
               radiosity: bool = False) -> np.ndarray:
    """Linear, unclamped intensity (..., 3) at each point.

    `light_limit` clamps each light's contribution per channel (the notes' 1/m) before the
    sum; the ambient term is added afterwards. `colours` (..., 3), the surface's own colour at
    each point (a mesh's vertex colours), scales the material's ambient and diffuse colours:
    Ka*Ca and Kd*Cd with Ca and Cd varying over the surface. `visibility`, one array per
    light, (...) or (..., 3): how much of the light reaches each point, 1 where it sees the
    light, 0 in shadow, between through transparent surfaces (the trace mode). `model`
    "physical" takes each light's term from physical_term instead. With `radiosity` the
    colours are a radiosity solution: the ambient term is Ka times them (no Ia), and they
    do not tint the diffuse colour (which radiosity_scene makes 0).
    """
    points = np.asarray(points, dtype=np.float64)
    normals = np.asarray(normals, dtype=np.float64)
    tint = np.ones(points.shape) if colours is None else np.asarray(colours, np.float64)
    intensity = np.multiply(ambient, material.ambient) * tint
    surface_diffuse = np.asarray(material.diffuse) * tint
    if radiosity:
        intensity = np.asarray(material.ambient, np.float64) * tint
        surface_diffuse = np.broadcast_to(np.asarray(material.diffuse, np.float64), tint.shape)
    for index, light in enumerate(lights):
        to_light, fatt = light_vector(points, light)
        n_dot_l = np.sum(normals * to_light, axis=-1)
        lit = n_dot_l > 0.0
        if specular == "phong":
            reflected = 2.0 * n_dot_l[..., None] * normals - to_light
            cosine = np.sum(reflected * views, axis=-1)
        else:
            halfway = normalise(to_light + views)
            cosine = np.sum(normals * halfway, axis=-1)
        spec = np.where(lit, cos_power(cosine, material.specpow, power), 0.0)
        diffuse = np.maximum(n_dot_l, 0.0)
        term = (surface_diffuse * diffuse[..., None]
                + np.asarray(material.specular) * spec[..., None])
        if model == "physical":
            term = physical_term(n_dot_l, normals, to_light, views, surface_diffuse, material,
                                 fresnel_model)
        if material.translucency > 0.0:
            term = np.where(lit[..., None], term,
                            transmitted_term(n_dot_l, normals, to_light, views, material))
        contribution = fatt[..., None] * np.asarray(light.colour) * term
        if visibility is not None:   # per point (...) or per point and channel (..., 3)
            seen = np.asarray(visibility[index], np.float64)
            contribution = contribution * (seen[..., None] if seen.ndim < points.ndim else seen)
        if light_limit is not None:
            contribution = np.minimum(contribution, light_limit)
        intensity += contribution
    return intensity


def normalise_intensity(intensity: np.ndarray, mode: str = "saturate",
                        divisor: float = 1.0) -> np.ndarray:
    """Bring linear intensity (..., 3) into range as the output pass does, before saturation.

    `max` divides a pixel's channels by the largest where it exceeds 1 (keeping hue and
    saturation); `frame` and `sequence` divide by one `divisor` for the image or animation.
    `saturate` and `clamp` leave the values to saturation (clamp acts per light, earlier).
    """
    intensity = np.asarray(intensity, dtype=np.float64)
    if mode == "max":
        largest = intensity.max(axis=-1, keepdims=True)
        return np.where(largest > 1.0, intensity / np.maximum(largest, 1.0), intensity)
    if mode in ("frame", "sequence"):
        return intensity / divisor
    return intensity


def to_pixels(intensity: np.ndarray, gamma: float = 1.0) -> np.ndarray:
    """round(255 * saturate(I)^(1/gamma)) as uint8."""
    value = np.clip(intensity, 0.0, 1.0)
    if gamma != 1.0:
        value = value ** (1.0 / gamma)
    return np.floor(value * 255.0 + 0.5).astype(np.uint8)
