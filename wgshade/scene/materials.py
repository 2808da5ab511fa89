"""Materials: the notes' per-channel reflection coefficients, and its five brass surfaces (the
same blocks stand verbatim in scenes/brass.ray)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from wgshade.scene.errors import RGB, InputError, SceneWarning, _vec3
from wgshade.scene.options import PHYSICAL_DEFAULT_INDEX
from wgshade.scene.textures import SolidTexture


@dataclass
class Material:
    """Per-channel reflection coefficients, as in the notes' brass surfaces.

    `ambient`, `diffuse` and `specular` are the products Ka*Ca, Kd*Cd and Ks*Cs of the notes.
    `reflect` weights what a mirrored ray sees, in the trace mode (the raster modes cast none).
    `texture` (H, W, 3 or 4; 8-bit, or 0 to 1), row 0 the image's top: the surface's colour
    over the mesh's uvs, which scales ambient and diffuse as vertex colours do. `textures`:
    Rayshade's solid textures, evaluated at each shading point.
    The defaults are Rayshade's default surface (its surfdef.c), the one default of wgshade:
    for objects of scene files with no surface, bare mesh files and the API alike.
    """

    ambient: RGB = (0.1, 0.1, 0.1)
    diffuse: RGB = (0.6, 0.6, 0.6)
    specular: RGB = (0.5, 0.5, 0.5)
    specpow: float = 12.0
    reflect: float = 0.0
    name: str = ""
    texture: np.ndarray | None = field(default=None, compare=False, repr=False)
    shadowed: bool = True   # False: Rayshade's surface `noshadow`, never in shadow
    # The trace mode's transmission, Rayshade's: the share `transp` of what lies behind seen
    # through the surface, tinted by `body`, bent by the index of refraction `index`, and
    # inside the solid scaled by `extinct` to the power of the distance travelled.
    transp: float = 0.0
    index: float = 1.0
    body: RGB = (1.0, 1.0, 1.0)
    extinct: float = 1.0
    # The physical model: Beckmann's rms slope of the microfacets, and for a metal its complex
    # index of refraction n + ik per channel (a conductor: no diffuse term, coloured Fresnel).
    roughness: float = 0.3
    conductor: tuple[RGB, RGB] | None = None
    # Radiosity: the radiance the surface emits, in pixel units (an emitter of 0.5 alone, seen
    # straight on, is 0.5); drawn with radiosity only.
    emit: RGB = (0.0, 0.0, 0.0)
    # Rayshade's translucency (`translu K R G B STEXP`), the notes' incoherent transmission: a
    # light behind the surface comes through it, K x (translucent x (-N.L) + body x
    # (-R.V)^stexp), in every mode.
    translucency: float = 0.0
    translucent: RGB = (0.0, 0.0, 0.0)
    stexp: float = 0.0
    # Rayshade's solid textures (`texture checker|marble|wood|fbm|bump|fbmbump ...`), applied
    # in order at each shading point (wgshade/scene/textures.py).
    textures: tuple[SolidTexture, ...] = field(default=(), compare=False, repr=False)

    def __post_init__(self) -> None:
        self.textures = tuple(self.textures)
        if not all(isinstance(texture, SolidTexture) for texture in self.textures):
            raise InputError("a material's textures must be wgshade SolidTextures")
        if self.texture is not None:
            self.texture = _texture_texels(self.texture, self.name or "material")
        self.ambient = _vec3(self.ambient, "material ambient")
        self.diffuse = _vec3(self.diffuse, "material diffuse")
        self.specular = _vec3(self.specular, "material specular")
        for name in ("ambient", "diffuse", "specular"):
            colour = getattr(self, name)
            if max(colour) > 1.0:
                warnings.warn(f"material {self.name + ' ' if self.name else ''}{name} "
                              f"{colour} has a value above 1: colours run from 0 to 1 "
                              "(divide 0-255 values by 255)", SceneWarning, stacklevel=3)
        if not math.isfinite(self.specpow) or self.specpow < 0:
            raise InputError(f"specpow must be a finite number >= 0, got {self.specpow!r}")
        self.body = _vec3(self.body, "material body")
        self.translucent = _vec3(self.translucent, "material translucent colour")
        self.emit = _vec3(self.emit, "material emit")
        if min(self.emit) < 0.0:
            raise InputError(f"emit must be 0 or more in each channel, got {self.emit}")
        for name in ("reflect", "transp", "extinct", "translucency", "stexp"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise InputError(f"{name} must be a finite number >= 0, got {value!r}")
        if not (math.isfinite(self.index) and self.index > 0.0):
            raise InputError(f"index must be a number above 0, got {self.index!r}")
        if not (math.isfinite(self.roughness) and 0.001 <= self.roughness <= 10.0):
            raise InputError(f"roughness must be 0.001 to 10, got {self.roughness!r}")
        if self.conductor is not None:
            n, k = (_vec3(part, "conductor index") for part in self.conductor)
            if min(n) <= 0.0 or min(k) < 0.0:
                raise InputError(f"a conductor needs n > 0 and k >= 0, got n {n} k {k}")
            self.conductor = (n, k)

    @property
    def translucent_light(self) -> tuple[RGB, RGB]:
        """What a light behind the surface brings through it: K x translucent, the diffuse
        transmission, and K x body, the transmitted highlight's colour."""
        k = self.translucency
        return (tuple(k * c for c in self.translucent),   # type: ignore[return-value]
                tuple(k * c for c in self.body))

    def complex_index(self) -> tuple[RGB, RGB]:
        """n and k per channel, as the physical model's Fresnel equation takes them."""
        if self.conductor is not None:
            return self.conductor
        index = PHYSICAL_DEFAULT_INDEX if self.index == 1.0 else self.index
        return (index, index, index), (0.0, 0.0, 0.0)


def _texture_texels(image: object, name: str) -> np.ndarray:
    """An image as (H, W, 4) 8-bit RGBA texels, the texture's upload format."""
    array = np.asarray(image)
    if array.ndim == 2:
        array = array[..., None]
    if array.ndim != 3 or array.shape[2] not in (1, 3, 4) or min(array.shape[:2]) < 1:
        raise InputError(f"{name}: a texture must be an (H, W, 3) or (H, W, 4) image, got "
                         f"{array.shape}")
    if not np.issubdtype(array.dtype, np.integer):
        if not np.all(np.isfinite(array)) or array.min() < 0.0 or array.max() > 1.0:
            raise InputError(f"{name}: texture values must run from 0 to 1 (or be 8-bit)")
        array = np.round(array * 255.0)
    rgb = np.broadcast_to(array[..., :3], array.shape[:2] + (3,)).astype(np.uint8)
    return np.ascontiguousarray(np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255,
                                                             np.uint8)], axis=2))


_BRASS_AMBIENT = (0.17, 0.10, 0.01)
_BRASS_DIFFUSE = (0.45, 0.29, 0.04)

# Copper's measured refractive index n at 650, 550 and 450 nm (M. R. Querry, Optical
# constants, CRDC-CR-85034, 1985; refractiveindex.info, Cu ingot): brass is two parts copper.
COPPER_INDEX = (0.326, 0.825, 1.167)


def specpow_roughness(specpow: float) -> float:
    """The Beckmann roughness m whose lobe a Blinn exponent n matches, n = 2 / m^2 - 2
    (Walter, Marschner, Li and Torrance 2007)."""
    return math.sqrt(2.0 / (specpow + 2.0))


def conductor_of(reflectance: Sequence[float], n: Sequence[float]) -> tuple[RGB, RGB]:
    """(n, k) per channel: the index n given, and the extinction k that makes the reflectance
    at normal incidence, ((n - 1)^2 + k^2) / ((n + 1)^2 + k^2), equal `reflectance`."""
    r, index = np.asarray(reflectance, float), np.asarray(n, float)
    k = np.sqrt((r * (index + 1.0) ** 2 - (index - 1.0) ** 2) / (1.0 - r))
    return (tuple(index.tolist()), tuple(k.tolist()))  # type: ignore[return-value]


def _brass(specular: RGB, specpow: float, reflect: float, name: str,
           metal: bool) -> Material:
    """One of the notes' surfaces with physical parameters too: the roughness its specpow
    matches; where its highlight is coloured, a metal whose Fresnel reflectance at normal
    incidence is its specular colour (copper's n, the k that gives it); where white, a
    dielectric (lacquered brass: index 1.5, the physical model's default). Rounded to 4
    places, as scenes/brass.ray writes them."""
    conductor = None
    if metal:
        n, k = conductor_of(specular, COPPER_INDEX)
        conductor = (n, tuple(round(value, 4) for value in k))
    return Material(_BRASS_AMBIENT, _BRASS_DIFFUSE, specular, specpow, reflect, name,
                    roughness=round(specpow_roughness(specpow), 4),
                    conductor=conductor)  # type: ignore[arg-type]


BRASS: dict[str, Material] = {
    "abrass": _brass((0.9, 0.9, 0.2), 35.0, 0.1, "abrass", metal=True),
    "bbrass": _brass((0.9, 0.9, 0.2), 35.0, 0.4, "bbrass", metal=True),
    "cbrass": _brass((0.9, 0.9, 0.9), 35.0, 0.1, "cbrass", metal=False),
    "dbrass": _brass((0.3, 0.3, 0.3), 10.0, 0.0, "dbrass", metal=False),
    "ebrass": _brass((0.1, 0.1, 0.1), 2.0, 0.0, "ebrass", metal=False),
}

# The notes' captions for each surface.
BRASS_CAPTIONS: dict[str, str] = {
    "abrass": "large specpower, higher reflection, yellow specular",
    "bbrass": "large specpower, low reflection, yellow specular",
    "cbrass": "large specpower, low reflection, white specular",
    "dbrass": "large specpower, no reflection, white specular",
    "ebrass": "small specpower, no reflection, white specular",
}
