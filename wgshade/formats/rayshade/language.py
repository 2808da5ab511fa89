"""The scene language's vocabulary (statements, primitives, transforms, surface properties, functions) and what a parse builds: parts, solids and the scene's state."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from wgshade.formats.rayshade.tokens import Token
from wgshade.scene.atmosphere import Atmosphere
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Csg, Mesh
from wgshade.scene.textures import SolidTexture, TextureImage

SURFACE_PROPERTIES = {"ambient": 3, "diffuse": 3, "specular": 3, "specpow": 1, "reflect": 1,
                      "transp": 1, "index": 1, "body": 3, "extinct": 1, "translu": 5,
                      "noshadow": 0, "roughness": 1, "conductor": 6, "emit": 3}
# Rayshade's lexer's other spellings of surface properties (lex.l).
SURFACE_SYNONYMS = {"reflective": "reflect", "transparent": "transp", "translucency": "translu"}
PRIMITIVES = ("sphere", "triangle", "triangleuv", "poly", "polygon", "plane", "box", "cylinder", "cone",
              "disc", "torus", "mesh", "triangles", "list", "grid", "object", "union",
              "intersect", "difference", "blob", "heightfield")
TRANSFORMS = ("translate", "scale", "rotate", "transform")
CONTAINERS = ("list", "grid", "union", "intersect", "difference")
# The statements that Rayshade's grammar allows inside a list, grid or CSG block.
BLOCK_STATEMENTS = ("surface", "applysurf", "name")
# Words that can follow a primitive's keyword without being a surface name.
RESERVED_WORDS = set(PRIMITIVES) | set(TRANSFORMS) | {"end", "v", "n", "t", "name", "texture",
                                                      "cursurf"}
# Statements of Rayshade's that only a ray tracer uses, with the number of values they take
# (filter's: box or gauss, and perhaps a width).
RAY_TRACER_OPTIONS = {"jittered": 0, "shadowtransp": 0, "contrast": 3,
                      "report": 0, "verbose": 0, "quiet": 0, "window": 4, "crop": 4,
                      "frames": 1, "starttime": 1, "shutter": 1, "framelength": 1,
                      "eyesep": 1, "outfile": 1, "filter": 0}
# The words that start a statement (or an object's transform or texture): where skipping
# what wgshade does not draw stops.
STATEMENT_WORDS = set(PRIMITIVES) | set(TRANSFORMS) | set(RAY_TRACER_OPTIONS) | {
    "end", "light", "surface", "name", "texture", "eyep", "lookp", "up", "fov", "screen",
    "resolution", "define", "applysurf", "background", "projection", "shading", "specpower",
    "normalise", "viewer", "interpolation", "tessellation", "normals", "crease", "maxdepth",
    "cutoff", "sample", "gamma", "model", "fresnel", "radiosity", "aperture", "focaldist",
    "atmosphere", "print"}
# The effects an atmosphere statement lists (Rayshade's EffectType).
ATMOSPHERIC_EFFECTS = ("fog", "mist", "fogdeck")
FUNCTIONS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin,
             "acos": math.acos, "atan": math.atan, "sqrt": math.sqrt, "abs": abs,
             "exp": math.exp, "log": math.log, "floor": math.floor, "ceil": math.ceil,
             "dtor": math.radians, "rtod": math.degrees}
NAMED_CONSTANTS = {"PI": math.pi, "pi": math.pi}
# Rayshade's textures that wgshade parses and does not draw, with what the warning says.
UNDRAWN_TEXTURES: dict[str, str] = {}
# Rayshade's DefaultSurface (surfdef.c), for objects given no surface: the API's Material().
DEFAULT_SURFACE = Material(name="default")
# A surface statement starts from Rayshade's SurfaceCreate(): black, specpow 15.
NEW_SURFACE = Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0), specpow=15.0)
# Rayshade adds no highlight where specpow is below this (shade.c's EPSILON).
RAYSHADE_EPSILON = 1e-5


@dataclass(eq=False)
class FileSolid:
    """One CSG object of the file (each placing of a named one its own): its shape over the
    ordinals of its parts (Part.leaf)."""

    shape: Csg


@dataclass
class Part:
    """One mesh of an object, or an infinite plane (a point and its normal, made into a mesh
    once the scene's extent is known), with its own surface or None (to inherit one), and the
    CSG solid it is the `leaf`-th object of, if any."""

    mesh: Mesh | None
    surface: Material | None
    plane: tuple[np.ndarray, np.ndarray] | None = None
    solid: FileSolid | None = None
    leaf: int = -1
    textures: tuple[SolidTexture, ...] = ()   # its own first, then its containers'

    def with_surface(self, surface: Material | None) -> Part:
        """The part, with `surface` where it has none of its own."""
        return replace(self, surface=self.surface or surface)


@dataclass
class Tessellation:
    """How finely curved primitives are cut into triangles."""

    sphere_subdivisions: int = 4
    segments: int = 64
    sphere_grid: tuple[int, int] | None = None  # (slices, stacks): longitude-latitude spheres


@dataclass
class ParseState:
    camera: dict[str, object] = field(default_factory=dict)
    lights: list[Light] = field(default_factory=list)
    ambient: tuple[float, float, float] = (1.0, 1.0, 1.0)
    background: tuple[float, float, float] = (0.0, 0.0, 0.0)
    surfaces: dict[str, Material] = field(default_factory=dict)
    named: dict[str, list[Part]] = field(default_factory=dict)
    defines: dict[str, float] = field(default_factory=dict)
    # Rayshade's current surface (applysurf) of each open aggregate, the file's own first: a
    # primitive with no surface takes the one current where it stands; None is the default.
    current_surfaces: list[Material | None] = field(default_factory=lambda: [None])
    options: dict[str, object] = field(default_factory=dict)
    parts: list[Part] = field(default_factory=list)
    fov_token: Token | None = None
    camera_token: Token | None = None   # the last eyep, lookp or up
    shadow_token: Token | None = None   # the first light that casts shadows
    reflect_token: Token | None = None  # the first surface that reflects
    transp_token: Token | None = None   # the first surface that lets light through
    see_through_texture: Token | None = None   # the first sky or cloud (which sets transp)
    csg_token: Token | None = None      # the first CSG intersect or difference
    soft_light_token: Token | None = None   # the first extended light
    atmosphere: Atmosphere | None = None      # the last atmosphere statement's
    atmosphere_token: Token | None = None
    warned: set[str] = field(default_factory=set)
    images: dict[str, TextureImage] = field(default_factory=dict)   # by path: read once
    averaged_normals: bool = False
    crease: float | None = None   # degrees; None: the notes' plain averaging
