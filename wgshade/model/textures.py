"""Rayshade's solid textures in numpy (libtext's checker.c, marble.c, wood.c, fbm.c, bump.c,
fbmbump.c, stripe.c, blotch.c, cloud.c, sky.c, windy.c, mount.c, gloss.c and textaux.c; the
mappings in mappings.py, image textures' lookup in images.py): the reference the tests trust; its twin is wgsl/model/textures.wgsl.

A material's textures, applied in order at a point, leave the surface there (SurfaceAt: its
colours, specpow, transparency, ...), which surface it began from (0: the object's own, k: the
k-th texture surface's) and the shading normal.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from wgshade.model.images import image_values
from wgshade.model.mappings import Mapped, mapped_uv
from wgshade.model.noise import chaos, dnoise3, fbm, noise3, vfbm
from wgshade.scene.materials import Material
from wgshade.scene.shapes import Shape
from wgshade.scene.textures import SolidTexture


def texture_points(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """World points (..., 3) in the texture's space."""
    matrix = texture.to_texture
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def checker_odd(points: np.ndarray) -> np.ndarray:
    """checker.c: the cells where the whole parts of x, y and z (taken as 1 - p where p <= 0)
    sum to an odd number, which take the checker's surface."""
    whole = np.floor(np.where(points > 0.0, points, 1.0 - points)).astype(np.int64)
    return whole.sum(axis=-1) % 2 == 1


def marble_value(points: np.ndarray) -> np.ndarray:
    """textaux.c's Marble: ((sin(8 Chaos(p, 6) + 7 z) + 1) / 2)^0.77."""
    return (0.5 * (np.sin(8.0 * chaos(points, 6) + 7.0 * points[..., 2]) + 1.0)) ** 0.77


def wood_colour(points: np.ndarray) -> np.ndarray:
    """wood.c: the rings' colour (..., 3)."""
    noise = chaos(points, 7)
    t = np.sin(np.sin(8.0 * noise + 7.0 * points[..., 0] + 3.0 * points[..., 1]))
    layer = np.abs(t)
    perturb = np.abs(np.sin(40.0 * noise + 50.0 * points[..., 2]))
    brown = (0.5 * (layer + 1.0)) ** 0.6 * (0.6 * perturb + 0.3)
    green_layer = (0.5 * (layer + 1.0)) ** 0.6 * (0.2 * perturb + 0.8)
    green = 0.5 * np.abs(layer) ** 0.3
    red = (0.5 * brown + 0.35 * green_layer) * 2.0 * green
    blue = (0.25 * brown + 0.35 * green_layer) * 2.0 * green
    green = green * np.maximum(brown, green_layer) * (0.15 * perturb + 0.85)
    return np.stack([red, green, blue], axis=-1)


def fbm_value(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """fbm.c: offset where fBm is below thresh, else offset + scale (fBm - thresh)."""
    value = fbm(points, texture.omega, texture.value("lambda"), int(texture.value("octaves")))
    offset, scale, thresh = (texture.value(name) for name in ("offset", "scale", "thresh"))
    return np.where(value < thresh, offset, offset + scale * (value - thresh))


def mapped(texture: SolidTexture, value: np.ndarray) -> np.ndarray:
    """The colour (..., 3) a value scales by: its colour map's entry at int(255 value) (fbm.c
    clamps it to 0..255, marble.c takes values that lie in 0..1), or the value itself."""
    if texture.colormap is None:
        return np.repeat(value[..., None], 3, axis=-1)
    index = np.clip(np.trunc(255.0 * value), 0, 255).astype(np.int64)
    return texture.colormap[index]


def stripe_bump(texture: SolidTexture, mapped: Mapped) -> tuple[np.ndarray, np.ndarray,
                                                                np.ndarray]:
    """stripe.c at each point: (on its surface, fu, fv). Each unit cell of (u, v) has the
    stripe's surface where u or v (their fractions) is below the width; beyond it, a bump of
    height `bump` (the slope fu or fv by the side of it: up the low sides, down the high)
    along the edges, to 2 widths in from the low sides and 1 from the high ones; flat
    within."""
    width, bump = texture.value("width"), texture.value("bump")
    u, v = mapped.u - np.floor(mapped.u), mapped.v - np.floor(mapped.v)
    flat = (u > 2 * width) & (v > 2 * width) & (u <= 1.0 - width) & (v <= 1.0 - width)
    stripe = ~flat & ((u < width) | (v < width))
    u, v = (u - width) / (1.0 - width), (v - width) / (1.0 - width)
    below, left = v < u, v < 1.0 - u
    fu = np.where(below, np.where(left, 0.0, bump), np.where(left, -bump, 0.0))
    fv = np.where(below, np.where(left, -bump, 0.0), np.where(left, 0.0, bump))
    edge = ~flat & ~stripe
    return stripe, np.where(edge, fu, 0.0), np.where(edge, fv, 0.0)


def make_bump(normal: np.ndarray, mapped: Mapped, fu: np.ndarray, fv: np.ndarray
              ) -> np.ndarray:
    """vecmath.c's MakeBump: n + fu (n x dpdv) - fv (n x dpdu), made unit."""
    return unit(normal + fu[..., None] * np.cross(normal, mapped.dpdv)
                - fv[..., None] * np.cross(normal, mapped.dpdu))


def blotch_weight(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """blotch.c: the blotch surface's weight, (Noise3 - mix) / (1 - mix) where Noise3 is above
    mix, else 0."""
    mix = texture.value("mix")
    value = noise3(points)
    return np.where(value > mix, (value - mix) / (1.0 - mix), 0.0)


def fbm_unit(texture: SolidTexture, points: np.ndarray, maxval: float) -> np.ndarray:
    """fBm mapped from [-maxval, maxval] to [0, 1], (maxval + fBm) / (2 maxval)."""
    value = fbm(points, texture.omega, texture.value("lambda"), int(texture.value("octaves")))
    return (maxval + value) * 0.5 / maxval


def sky_value(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """sky.c's It: fBm in [0, 1] (maxval 1 / (1 - omega)), from lthresh (0) to cthresh (1),
    clamped, to the power scale (unless scale is 0)."""
    value = fbm_unit(texture, points, 1.0 / (1.0 - texture.omega))
    low, high = texture.value("lthresh"), texture.value("cthresh")
    value = np.clip((value - low) / (high - low), 0.0, 1.0)
    scale = texture.value("scale")
    return value ** scale if scale != 0.0 else value


def cloud_value(texture: SolidTexture, points: np.ndarray, origins: np.ndarray,
                directions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """cloud.c: (transparency, It) for rays (origins, unit directions, in to_ray's space) meeting
    the points. It is fBm in [0, 1] by Rayshade's maxval 1 / (1 - beta), beta = 1 + 2h; the
    limb term is 1 where the ray aims at the unit sphere's centre, 0 along its limb; the
    transparency 1 - (It - cthresh - (lthresh - cthresh)(1 - limb)) / transcale, clamped, and 1
    for a ray from within the sphere (|origin|^2 < 1 + 1e-5)."""
    beta = 1.0 + 2.0 * texture.value("h")
    value = np.clip(fbm_unit(texture, points, 1.0 / (1.0 - beta)), 0.0, 1.0)
    squared = np.sum(origins * origins, axis=-1)
    outside = squared >= 1.0 + 1e-5
    distance = np.sqrt(np.where(outside, squared, 2.0))
    limb_cos = np.sqrt(np.where(outside, squared, 2.0) - 1.0) / distance
    aim = -np.sum(origins * directions, axis=-1) / distance
    limb = (aim - limb_cos) / (1.0 - limb_cos)
    low, high = texture.value("cthresh"), texture.value("lthresh")
    transp = 1.0 - (value - low - (high - low) * (1.0 - limb)) / texture.value("transcale")
    return np.where(outside, np.clip(transp, 0.0, 1.0), 1.0), value


def windy_bump(texture: SolidTexture, points: np.ndarray) -> np.ndarray:
    """textaux.c's Windy (..., 3): a wind field (cscale Chaos(wscale p, 7), or 1 where cscale
    is 0) scales octaves of DNoise3 at tscale^k p (k from 1, weighed by the field times
    hscale^(k-1)) added to bscale DNoise3(p); all times field + offset."""
    wscale, cscale, bscale, tscale, hscale, offset = (texture.value(name) for name in (
        "wscale", "cscale", "bscale", "tscale", "hscale", "offset"))
    field = cscale * chaos(points * wscale, 7) if cscale != 0.0 else np.ones(points.shape[:-1])
    bump = bscale * dnoise3(points)
    weight, scale = field, 1.0
    for _ in range(int(texture.value("octaves"))):
        scale *= tscale
        bump = bump + weight[..., None] * dnoise3(points * scale)
        weight = weight * hscale
    return bump * (field + offset)[..., None]


def mount_index(texture: SolidTexture, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """mount.c: the colour map's entry int(256 (z + turb Chaos(p, 7) - slope (1 - n_z))),
    clamped to 0..255 (int truncating towards 0)."""
    height = (points[..., 2] + texture.value("turb") * chaos(points, 7)
              - texture.value("slope") * (1.0 - normals[..., 2]))
    return np.clip(np.trunc(height * 256.0), 0, 255).astype(np.int64)


def coordinate_axes(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """vecmath.c's VecCoordSys: u = (-n_y, n_x, 0) made unit (or, where that is 0, (n_z, 0,
    -n_x)), v = n x u made unit."""
    first = np.stack([-normals[..., 1], normals[..., 0], np.zeros(normals.shape[:-1])], -1)
    other = np.stack([normals[..., 2], np.zeros(normals.shape[:-1]), -normals[..., 0]], -1)
    flat = np.linalg.norm(first, axis=-1, keepdims=True) == 0.0
    u = unit(np.where(flat, other, first))
    return u, unit(np.cross(normals, u))


def glossed(texture: SolidTexture, normals: np.ndarray, sample: tuple[float, float]
            ) -> np.ndarray:
    """gloss.c: the normal moved by (1 - glossiness) times the sample's point (x, y) of the
    unit square along VecCoordSys's axes, made unit."""
    u, v = coordinate_axes(normals)
    moved = (1.0 - texture.value("glossiness")) * (sample[0] * u + sample[1] * v)
    return unit(normals + moved)


# A surface's values at each point, as Rayshade's SurfaceBlend blends them.
SURFACE_COLOURS = ("ambient", "diffuse", "specular", "body")
SURFACE_NUMBERS = ("specpow", "reflect", "transp", "index", "extinct")


@dataclass
class SurfaceAt:
    """A surface's values at each point: its colours (..., 3) and numbers (...). It stands
    for a Material in illuminate() (which reads only these and translucency)."""

    ambient: np.ndarray
    diffuse: np.ndarray
    specular: np.ndarray
    body: np.ndarray
    specpow: np.ndarray
    reflect: np.ndarray
    transp: np.ndarray
    index: np.ndarray
    extinct: np.ndarray
    shadowed: np.ndarray
    translucency: float = 0.0

    @classmethod
    def of(cls, material: Material, shape: tuple[int, ...]) -> SurfaceAt:
        return cls(**{name: np.broadcast_to(np.asarray(getattr(material, name), np.float64),
                                            shape + (3,)).copy() for name in SURFACE_COLOURS},
                   **{name: np.full(shape, float(getattr(material, name)))
                      for name in SURFACE_NUMBERS},
                   shadowed=np.full(shape, material.shadowed))

    def where(self, mask: np.ndarray, other: SurfaceAt) -> SurfaceAt:
        """`other` where `mask`, else this."""
        return self.blended(other, mask.astype(np.float64))

    def blended(self, other: SurfaceAt, weight: np.ndarray) -> SurfaceAt:
        """surface.c's SurfaceBlend(this, other, 1 - weight, weight): each value the weighted
        sum, kept where weight is below 1e-5; shadowed where either is, or other's where this
        weighs below 1e-5."""
        keep = weight < 1e-5
        values = {}
        for item in fields(self):
            if item.name in ("shadowed", "translucency"):
                continue
            mine, theirs = getattr(self, item.name), getattr(other, item.name)
            w = weight if mine.ndim == weight.ndim else weight[..., None]
            k = keep if mine.ndim == keep.ndim else keep[..., None]
            values[item.name] = np.where(k, mine, (1.0 - w) * mine + w * theirs)
        shadowed = np.where(keep, self.shadowed, np.where(1.0 - weight < 1e-5, other.shadowed,
                                                           self.shadowed | other.shadowed))
        return SurfaceAt(**values, shadowed=shadowed)

    def times(self, factors: dict[str, np.ndarray]) -> SurfaceAt:
        """Its values named in `factors` scaled by them (colours by (..., 3), numbers by
        (...,))."""
        return replace(self, **{name: getattr(self, name) * factor
                                for name, factor in factors.items()})

    def scaled(self, ambient: np.ndarray, diffuse: np.ndarray,
               specular: np.ndarray | None = None) -> SurfaceAt:
        """Its ambient, diffuse (and specular) colours scaled by (..., 3) factors."""
        return SurfaceAt(**{**{item.name: getattr(self, item.name) for item in fields(self)},
                            "ambient": self.ambient * ambient, "diffuse": self.diffuse * diffuse,
                            "specular": self.specular * (1.0 if specular is None else specular)})


@dataclass
class TexturedSurface:
    """What a material's textures leave at each point."""

    surface: np.ndarray   # (...,) int: 0 the material itself, k its k-th texture surface
    at: SurfaceAt         # the surface's values there
    normal: np.ndarray    # (..., 3): the shading normal


def texture_surfaces(material: Material) -> list[Material]:
    """The surfaces a material's textures may put in place of its own (a checker's) or blend
    with it (a blotch's): its own first."""
    return [material] + [texture.surface for texture in material.textures
                         if texture.surface is not None]


def textured(material: Material, points: np.ndarray, normals: np.ndarray,
             shape: Shape | None = None, origins: np.ndarray | None = None,
             sample: tuple[float, float] = (0.0, 0.0),
             triangle: tuple[np.ndarray, np.ndarray] | None = None) -> TexturedSurface:
    """The material's textures applied in order at world `points` with shading `normals`
    (..., 3) facing the ray, as Rayshade's TextApply applies them, on the primitive `shape`
    (None: a mesh's triangles, whose (u, v) at the points map uv reads from `triangle`:
    mappings.triangle_uv's), met by rays from `origins` (cloud's; the origin where not
    given), of the sample whose point of the unit square is `sample` (gloss's)."""
    points = np.asarray(points, np.float64)
    origins = np.zeros(points.shape) if origins is None else np.asarray(origins, np.float64)
    surface = np.zeros(points.shape[:-1], np.int64)
    at = SurfaceAt.of(material, points.shape[:-1])
    normal = np.array(normals, np.float64)
    surfaces = 0
    for texture in material.textures:
        p = texture_points(texture, points)
        if texture.surface is not None:
            surfaces += 1
            own = SurfaceAt.of(texture.surface, points.shape[:-1])
        if texture.kind == "checker":
            odd = checker_odd(p)
            surface = np.where(odd, surfaces, surface)
            at = at.where(odd, own)
        elif texture.kind == "blotch":
            at = at.blended(own, blotch_weight(texture, p))
        elif texture.kind in ("marble", "wood", "fbm"):
            colour = (mapped(texture, marble_value(p)) if texture.kind == "marble"
                      else wood_colour(p) if texture.kind == "wood"
                      else mapped(texture, fbm_value(texture, p)))
            at = at.scaled(colour, colour)
        elif texture.kind == "mount":
            assert texture.colormap is not None
            colour = texture.colormap[mount_index(texture, p, normal)]
            at = at.scaled(colour, colour, colour)
        elif texture.kind == "sky":
            value = sky_value(texture, p)
            at = at.scaled(value[..., None], value[..., None])
            at.transp = 1.0 - value
        elif texture.kind == "cloud":
            ray_origins = texture_points(replace(texture, to_texture=texture.to_ray), origins)
            directions = unit(texture_points(replace(texture, to_texture=texture.to_ray),
                                             points) - ray_origins)
            transp, value = cloud_value(texture, p, ray_origins, directions)
            scale = texture.value("scale")
            opaque = (1.0 - transp)[..., None]
            at = at.scaled(opaque, opaque * (1.0 - scale + scale * value)[..., None])
            at.transp = transp
        elif texture.kind == "bump":
            normal = unit(normal + texture.value("size") * dnoise3(p))
        elif texture.kind == "stripe":
            found = mapped_uv(texture, points, normals, shape, triangle)
            stripe, fu, fv = stripe_bump(texture, found)
            surface = np.where(stripe, surfaces, surface)
            at = at.where(stripe, own)
            bumped = make_bump(normal, found, fu, fv)
            normal = np.where(stripe[..., None], normal, bumped)
        elif texture.kind == "fbmbump":
            displacement = vfbm(p, texture.omega, texture.value("lambda"),
                                int(texture.value("octaves")))
            normal = unit(normal + texture.value("offset")
                          + texture.value("scale") * displacement)
        elif texture.kind == "windy":
            normal = unit(normal + texture.value("scale") * windy_bump(texture, p))
        elif texture.kind == "gloss":
            normal = glossed(texture, normal, sample)
        elif texture.kind == "image":
            found = mapped_uv(texture, points, normals, shape, triangle)
            applied, colours, alpha, slopes = image_values(texture, found.u, found.v)
            if texture.component == "bump":
                bumped = make_bump(normal, found, slopes[..., 0], slopes[..., 1])
                normal = np.where(applied[..., None], bumped, normal)
                continue
            replaced = texture.component == "colour" and texture.surface is not None
            changed = (own if replaced else at).times(image_factors(texture.component, colours))
            # (partial coverage blends the changed surface in by alpha, SurfaceBlend)
            at = at.blended(changed, np.where(applied, np.where(alpha < 0.999, alpha, 1.0), 0.0))
            if replaced:
                surface = np.where(applied, surfaces, surface)
    return TexturedSurface(surface, at, normal)


def image_factors(component: str, colours: np.ndarray) -> dict[str, np.ndarray]:
    """What an image texture's component scales by its pixel's colours (..., 3): the colour
    component the ambient, diffuse and specular colours; a number its first channel."""
    if component == "colour":
        return {"ambient": colours, "diffuse": colours, "specular": colours}
    if component in SURFACE_COLOURS:
        return {component: colours}
    return {component: colours[..., 0]}


def unit(vectors: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(vectors, axis=-1, keepdims=True)
    return vectors / np.where(length > 0.0, length, 1.0)
