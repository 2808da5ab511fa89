"""Rayshade's solid textures, as a material carries them: each evaluated at the shading point in
its own 3-D texture space (the point in the space of the object it was written after, moved by
the inverse of the texture's own transforms), in the order Rayshade applies them.

What each does (wgshade/model/textures.py in numpy, wgsl/model/textures.wgsl on the device):
`checker` puts its surface in every other unit cube and `blotch` blends its surface with the
material where noise is above its mix; `marble`, `wood` and `fbm` scale the ambient and
diffuse colours (by a value, or a colour of a colour map), `mount` the ambient, diffuse and
specular colours by its colour map's entry at a noisy height; `sky` and `cloud` make the
surface transparent where fBm is low (`cloud` also by the ray's nearness to the limb of the
unit sphere in the object's space); `bump`, `fbmbump` and `windy` perturb the shading normal,
`gloss` by the sample's point of the unit square (blurring what it reflects and transmits
when the picture is sampled);
`stripe` (with a Mapping of the point to (u, v)) puts its surface in stripes along each
cell's low u and v edges and bumps the normal beside them; `image` (mapped likewise) scales
a surface value by an image's pixel at (u, v) (the colours, or one of them, or one number:
its `component`), or bumps the normal by the image's slopes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from wgshade.scene.errors import InputError

if TYPE_CHECKING:
    from wgshade.scene.materials import Material
    from wgshade.scene.objects import Scene

# The kinds drawn, numbered from 1 as WGSL numbers them (bit 1 << k of Model.texture_kinds).
TEXTURE_KINDS: tuple[str, ...] = ("checker", "marble", "wood", "fbm", "bump", "fbmbump",
                                   "stripe", "blotch", "cloud", "sky", "windy", "mount",
                                   "gloss", "image")
# The values each kind takes (Rayshade's grammar), in order.
TEXTURE_VALUES: dict[str, tuple[str, ...]] = {
    "checker": (),
    "marble": (),
    "wood": (),
    "fbm": ("offset", "scale", "h", "lambda", "octaves", "thresh"),
    "bump": ("size",),
    "fbmbump": ("offset", "scale", "h", "lambda", "octaves"),
    "stripe": ("width", "bump"),
    "blotch": ("mix",),
    "cloud": ("scale", "h", "lambda", "octaves", "cthresh", "lthresh", "transcale"),
    "sky": ("scale", "h", "lambda", "octaves", "cthresh", "lthresh"),
    "windy": ("scale", "wscale", "cscale", "bscale", "octaves", "tscale", "hscale", "offset"),
    "mount": ("turb", "slope"),
    "gloss": ("glossiness",),
    # (component: its index in IMAGE_COMPONENTS; smooth 1 for bilinear; tile: TileValue's)
    "image": ("component", "hi", "lo", "smooth", "tileu", "tilev"),
}
# What an image texture scales (imagetext.c): `colour`, Rayshade's default, the ambient, diffuse
# and specular colours by the pixel's (no range; in place of the texture's own surface where
# it has one, textsurf); each other the one value named by the pixel taken into the range
# lo..hi; `bump` moves the normal by the slopes to the next pixels. The last five need images
# of one channel.
IMAGE_COMPONENTS = ("colour", "ambient", "diffuse", "specular", "body", "reflect", "transp",
                    "specpow", "bump", "index")
ONE_CHANNEL_COMPONENTS = IMAGE_COMPONENTS[5:]
# The most pixels one image may have (a float each on the device, two with alpha).
MAX_IMAGE_PIXELS = 2048 * 2048
# The kinds that take a surface of their own (put in place of the object's, or blended with
# it), and those that need a colour map.
SURFACE_KINDS = ("checker", "stripe", "blotch")
COLORMAP_KINDS = ("mount",)
# The kinds that may make a surface let light through (the trace mode then traces it).
TRANSPARENT_KINDS = ("cloud", "sky")
# The kinds that find (u, v) by a Mapping (uv where none is given).
MAPPED_KINDS = ("stripe", "image")
# Rayshade's mappings of a point to (u, v) (mapping.c), as the scene language names them.
MAPPINGS = ("uv", "spherical", "cylindrical", "planar")
# Octaves beyond this add nothing a picture of 8 bits shows, and bound the shader's loops.
MAX_OCTAVES = 32


@dataclass(frozen=True, eq=False)
class Mapping:
    """How a texture finds (u, v) at a point (Rayshade's mapping.c). `uv`: the primitive's own
    (u, v), in its primitive space. The others in the texture's model space (its object's,
    before the texture's own transforms): `spherical` and `cylindrical` about `centre`, `up`
    their axis and `uaxis` where u = 0; `planar`: u and v the point's coordinates along `uaxis`
    and `up` (its v axis), with their cross product the third (Rayshade leaves its centre
    out: the point is taken as a vector). Unwritten, up is z (planar: y), uaxis x."""

    kind: str = "uv"
    centre: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] | None = None
    uaxis: tuple[float, float, float] = (1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        if self.kind not in MAPPINGS:
            raise InputError(f"unknown mapping {self.kind!r}; choose one of {', '.join(MAPPINGS)}")
        if self.up is None:
            object.__setattr__(self, "up", (0.0, 1.0, 0.0) if self.kind == "planar"
                               else (0.0, 0.0, 1.0))
        for name in ("centre", "up", "uaxis"):
            vector = np.asarray(getattr(self, name), np.float64)
            if vector.shape != (3,) or not np.all(np.isfinite(vector)):
                raise InputError(f"a mapping's {name} must be 3 finite numbers")
            object.__setattr__(self, name, tuple(float(value) for value in vector))
        if self.kind == "planar":
            if abs(np.linalg.det(self.planar_axes())) < 1e-12:
                raise InputError("a planar mapping's axes must not be parallel")
        elif np.linalg.norm(self.up) == 0.0 or np.linalg.norm(np.cross(self.up, self.uaxis)) == 0.0:
            raise InputError("degenerate mapping vector (up zero, or along uaxis)")

    def planar_axes(self) -> np.ndarray:
        """Columns: uaxis, v axis and their cross product: (u, v, w) of p solve A (u, v, w) = p."""
        return np.column_stack([self.uaxis, self.up, np.cross(self.uaxis, self.up)])

    def rows(self) -> np.ndarray:
        """3 x 4: takes a model point (x, y, z, 1) to (nx, ny, nz) in the mapping's axes about
        its centre (spherical, cylindrical: unit rows u, v, up, as mapping.c makes them), or to
        (u, v, w) (planar)."""
        matrix = np.zeros((3, 4))
        if self.kind == "planar":
            matrix[:, :3] = np.linalg.inv(self.planar_axes())
            return matrix
        up = np.array(self.up) / np.linalg.norm(self.up)   # type: ignore[arg-type]
        vaxis = np.cross(up, self.uaxis)
        vaxis /= np.linalg.norm(vaxis)
        uaxis = np.cross(vaxis, up)
        matrix[:, :3] = [uaxis / np.linalg.norm(uaxis), vaxis, up]
        matrix[:, 3] = -matrix[:, :3] @ np.array(self.centre)
        return matrix


@dataclass(frozen=True, eq=False)
class TextureImage:
    """An image texture's pixels as Rayshade holds them: `colours` (H, W, 1 or 3) bytes, row 0
    at v = 0 (the image's bottom row as it is seen), and `alpha` (H, W) bytes where it has
    coverage. `name`: its file, as errors name it."""

    colours: np.ndarray = field(repr=False)
    alpha: np.ndarray | None = field(default=None, repr=False)
    name: str = ""

    def __post_init__(self) -> None:
        colours = np.asarray(self.colours)
        if colours.ndim != 3 or colours.shape[2] not in (1, 3) or colours.dtype != np.uint8:
            raise InputError(f"image {self.name!r}: expected H x W x 1 or 3 bytes, got "
                             f"{colours.shape} {colours.dtype}")
        height, width = colours.shape[:2]
        if width < 1 or height < 1:
            raise InputError(f"image {self.name!r} has no pixels")
        if width * height > MAX_IMAGE_PIXELS:
            raise InputError(f"image {self.name!r} has {width} x {height} pixels; at most "
                             f"{MAX_IMAGE_PIXELS} are supported (scale it down)")
        if self.alpha is not None and (np.asarray(self.alpha).shape != (height, width)
                                       or np.asarray(self.alpha).dtype != np.uint8):
            raise InputError(f"image {self.name!r}: its alpha must be H x W bytes")

    @property
    def channels(self) -> int:
        return int(self.colours.shape[2])


@dataclass
class SolidTexture:
    """One of Rayshade's solid textures: its kind, `to_texture` (4 x 4) taking world points
    into its texture space, its values (TEXTURE_VALUES), the checker's, stripe's or blotch's
    other surface, a colour map (256 x 3, 0 to 1) where one is given, its mapping (the kinds
    that take (u, v)), the image of an image texture, and `own`, the inverse of its own transforms (model space into texture
    space: to_texture is own after the object's world-to-model). `to_ray` (4 x 4) takes world
    rays where Rayshade's TextRayToPrim puts cloud's: back through the object's own transforms
    into its primitive's space, then moved by the texture's own transforms (not their inverse,
    as the point is: Rayshade's prim2text.itrans)."""

    kind: str
    to_texture: np.ndarray = field(default_factory=lambda: np.eye(4))
    values: tuple[float, ...] = ()
    surface: Material | None = None
    colormap: np.ndarray | None = field(default=None, repr=False)
    mapping: Mapping | None = None
    own: np.ndarray = field(default_factory=lambda: np.eye(4))
    to_ray: np.ndarray = field(default_factory=lambda: np.eye(4))
    image: TextureImage | None = None

    def __post_init__(self) -> None:
        if self.kind not in TEXTURE_KINDS:
            raise InputError(f"unknown texture {self.kind!r}; choose one of "
                             f"{', '.join(TEXTURE_KINDS)}")
        wanted = TEXTURE_VALUES[self.kind]
        if len(self.values) != len(wanted):
            raise InputError(f"texture {self.kind} takes {len(wanted)} values "
                             f"({' '.join(wanted) or 'none'}), got {len(self.values)}")
        self.values = tuple(float(value) for value in self.values)
        if not all(np.isfinite(self.values)):
            raise InputError(f"texture {self.kind}: values must be finite, got {self.values}")
        if "octaves" in wanted:
            octaves = self.values[wanted.index("octaves")]
            if octaves != int(octaves) or not 0 <= octaves <= MAX_OCTAVES:
                raise InputError(f"texture {self.kind}: octaves must be a whole number 0 to "
                                 f"{MAX_OCTAVES}, got {octaves:g}")
        if "lambda" in wanted:
            try:
                omega = math.pow(self.value("lambda"), -0.5 * (1.0 + 2.0 * self.value("h")))
            except (ValueError, ZeroDivisionError):
                omega = math.nan
            if not math.isfinite(omega):
                raise InputError(f"texture {self.kind}: lambda {self.value('lambda'):g} gives "
                                 f"the octaves no finite weight (lambda^-(1 + 2h)/2, h "
                                 f"{self.value('h'):g})")
        if self.kind in SURFACE_KINDS and self.surface is None:
            raise InputError(f"texture {self.kind} needs a surface")
        if self.kind in MAPPED_KINDS and self.mapping is None:
            self.mapping = Mapping()
        if self.kind == "image":
            self.check_image()
        if self.kind in COLORMAP_KINDS and self.colormap is None:
            raise InputError(f"texture {self.kind} needs a colour map")
        self.to_texture = np.asarray(self.to_texture, np.float64)
        self.own = np.asarray(self.own, np.float64)
        self.to_ray = np.asarray(self.to_ray, np.float64)
        for matrix in (self.to_texture, self.own, self.to_ray):
            if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
                raise InputError("a texture's transform must be a finite 4 x 4 matrix")
        if self.colormap is not None:
            self.colormap = np.asarray(self.colormap, np.float64)
            if self.colormap.shape != (256, 3):
                raise InputError(f"a colour map has 256 RGB entries, got {self.colormap.shape}")

    def check_image(self) -> None:
        """An image texture's image and component (imagetext.c's ImageTextSetComponent)."""
        if self.image is None:
            raise InputError("texture image needs an image")
        component = self.value("component")
        if component != int(component) or not 0 <= component < len(IMAGE_COMPONENTS):
            raise InputError(f"texture image: component must be one of "
                             f"{', '.join(IMAGE_COMPONENTS)}")
        if self.component in ONE_CHANNEL_COMPONENTS and self.image.channels != 1:
            raise InputError(f"image {self.image.name!r} must have 1 channel for component "
                             f"{self.component} (it has {self.image.channels})")

    @property
    def component(self) -> str:
        """An image texture's component (IMAGE_COMPONENTS)."""
        return IMAGE_COMPONENTS[int(self.value("component"))]

    def value(self, name: str) -> float:
        return self.values[TEXTURE_VALUES[self.kind].index(name)]

    def moved(self, matrix: np.ndarray) -> SolidTexture:
        """The texture of an object moved by `matrix` (4 x 4): it moves with the object."""
        inverse = np.linalg.inv(matrix)
        return replace(self, to_texture=self.to_texture @ inverse, to_ray=self.to_ray @ inverse)

    def to_model(self) -> np.ndarray:
        """4 x 4: world points into the texture's model space (where mappings work)."""
        return np.linalg.inv(self.own) @ self.to_texture

    @property
    def omega(self) -> float:
        """fBm's weight from octave to octave, lambda^-(1 + 2h)/2 (fbm.c, sky.c, cloud.c)."""
        return math.pow(self.value("lambda"), -0.5 * (1.0 + 2.0 * self.value("h")))


def may_transmit(material: Material) -> bool:
    """Whether the surface may let light through: its transp, or a texture that makes it
    transparent (TRANSPARENT_KINDS) or puts in a surface of its own that is."""
    return material.transp > 0.0 or any(
        texture.kind in TRANSPARENT_KINDS
        or (texture.surface is not None and texture.surface.transp > 0.0)
        for texture in material.textures)


def has_gloss(scene: Scene) -> bool:
    """Whether some object of the scene has a gloss texture (whose normals each sample
    moves)."""
    return any(texture.kind == "gloss" for obj in scene.objects
               for texture in obj.material.textures)
