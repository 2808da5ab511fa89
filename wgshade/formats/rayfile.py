"""Rayshade's scene language (the subset a rasteriser can draw) and the notes' extensions.

Every error names file:line:column. Expressions are evaluated here, by a small evaluator of
numbers, names, + - * / ^ % and a few functions: nothing in a scene file runs code, and the
only files read are the ones it names as includes and meshes.
"""

from __future__ import annotations

import math
import os
import re
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from wgshade.formats.meshes import load_mesh_file
from wgshade.geometry import primitives
from wgshade.geometry.primitives import transformed
from wgshade.scene.camera import PROJECTIONS, Camera
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import CSG_OPERATIONS, MAX_CSG_OBJECTS, Csg, Mesh, Object, Scene
from wgshade.scene.options import (
    FRESNEL_MODELS,
    ILLUMINATION_MODELS,
    INTERPOLATIONS,
    NORMALISE_MODES,
    POWER_MODELS,
    SHADING_MODES,
    SPECULAR_MODELS,
    RenderOptions,
)


class SceneFileWarning(UserWarning):
    """Something in a scene file that a rasteriser cannot draw as written."""


@dataclass(frozen=True)
class Token:
    text: str
    kind: str  # "number", "word", "string", "(", ")", ","
    file: str
    line: int
    column: int

    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class ParseError(InputError):
    def __init__(self, token: Token | None, message: str, file: str = "") -> None:
        where = token.where() if token is not None else f"{file}: end of file"
        super().__init__(f"{where}: {message}")


MAX_INCLUDE_DEPTH = 16
MAX_NESTING = 64
MAX_TOKENS = 5_000_000

_TOKEN = re.compile(r"""
    (?P<space>[ \t\r\f\v]+)
  | (?P<newline>\n)
  | (?P<comment>/\*)
  | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
  | (?P<word>[A-Za-z_][A-Za-z0-9_.\-]*)
  | (?P<string>"[^"\n]*")
  | (?P<punct>[()\[\],+\-*/^%])
""", re.VERBOSE)


def tokenize(text: str, file: str, depth: int = 0, including: tuple[str, ...] | None = None,
             macros: dict[str, list[Token]] | None = None) -> list[Token]:
    """Tokens of a file, with #include expanded and object-like #define applied.

    `including` is the chain of files (real paths) that led here, the file itself last; a
    #define holds from where it stands to the end of the whole scene, across includes."""
    if depth > MAX_INCLUDE_DEPTH:
        raise InputError(f"{file}: includes nested more than {MAX_INCLUDE_DEPTH} deep")
    if including is None:
        including = (os.path.realpath(file),)
    tokens: list[Token] = []
    macros = {} if macros is None else macros
    line, line_start, position = 1, 0, 0
    at_line_start = True
    while position < len(text):
        column = position - line_start + 1
        if at_line_start and text.startswith("#", position):
            end = text.find("\n", position)
            end = len(text) if end < 0 else end
            directive = text[position + 1:end].strip()
            here = Token("#", "word", file, line, column)
            if directive.startswith("include"):
                match = re.fullmatch(r'include\s+[<"]([^">]+)[">]', directive)
                if not match:
                    raise ParseError(here, 'expected #include "file"')
                path = os.path.join(os.path.dirname(file), match.group(1))
                real = os.path.realpath(path)
                if real in including:
                    chain = including[including.index(real):] + (real,)
                    raise ParseError(here, "include cycle: " + " -> ".join(
                        os.path.basename(name) for name in chain))
                if not os.path.isfile(path):
                    raise ParseError(here, f"include file {match.group(1)} not found")
                try:
                    with open(path, encoding="utf-8", errors="replace") as stream:
                        included = stream.read()
                except OSError as error:
                    raise ParseError(here, f"cannot read {match.group(1)}: {error.strerror}") \
                        from None
                tokens += tokenize(included, path, depth + 1, including + (real,), macros)
            elif directive.startswith("define"):
                parts = directive.split(None, 2)
                if len(parts) < 2 or not re.fullmatch(r"[A-Za-z_]\w*", parts[1]):
                    raise ParseError(here, "expected #define NAME VALUE")
                body = tokenize(parts[2] if len(parts) > 2 else "", file, depth + 1, including,
                                dict(macros))
                macros[parts[1]] = [replace(t, line=line) for t in body]
            # Any other line starting with # is a comment.
            position = end
            continue
        match = _TOKEN.match(text, position)
        if match is None:
            raise ParseError(Token(text[position], "?", file, line, column),
                             f"unexpected character {text[position]!r}")
        kind = match.lastgroup
        value = match.group()
        if kind == "newline":
            line += 1
            line_start = match.end()
            at_line_start = True
            position = match.end()
            continue
        if kind != "space":
            at_line_start = False
        if kind == "comment":
            end = text.find("*/", position + 2)
            if end < 0:
                raise ParseError(Token("/*", "?", file, line, column), "unterminated comment")
            for offset in [m.start() for m in re.finditer("\n", text[position:end])]:
                line += 1
                line_start = position + offset + 1
            position = end + 2
            continue
        if kind != "space":
            token = Token(value, "punct" if kind == "punct" else kind or "?", file, line, column)
            if kind == "word" and value in macros:
                tokens += [replace(t, line=line, column=column) for t in macros[value]]
            else:
                tokens.append(token)
            if len(tokens) > MAX_TOKENS:
                raise ParseError(token, "scene file too large")
        position = match.end()
    return tokens


SURFACE_PROPERTIES = {"ambient": 3, "diffuse": 3, "specular": 3, "specpow": 1, "reflect": 1,
                      "transp": 1, "index": 1, "body": 3, "extinct": 1, "translu": 5,
                      "noshadow": 0, "roughness": 1, "conductor": 6, "emit": 3}
# Rayshade's lexer's other spellings of surface properties (lex.l).
SURFACE_SYNONYMS = {"reflective": "reflect", "transparent": "transp", "translucency": "translu"}
PRIMITIVES = ("sphere", "triangle", "poly", "polygon", "plane", "box", "cylinder", "cone",
              "disc", "torus", "mesh", "triangles", "list", "grid", "object", "union",
              "intersect", "difference", "blob", "heightfield")
TRANSFORMS = ("translate", "scale", "rotate", "transform")
CONTAINERS = ("list", "grid", "union", "intersect", "difference")
# The statements that Rayshade's grammar allows inside a list, grid or CSG block.
BLOCK_STATEMENTS = ("surface", "applysurf", "name")
# Words that can follow a primitive's keyword without being a surface name.
RESERVED_WORDS = set(PRIMITIVES) | set(TRANSFORMS) | {"end", "v", "n", "t", "name", "texture"}
# Statements of Rayshade's that only a ray tracer uses, with the number of values they take.
RAY_TRACER_OPTIONS = {"jittered": 0, "aperture": 1,
                      "focaldist": 1, "shadowtransp": 0, "contrast": 3,
                      "report": 0, "verbose": 0, "quiet": 0, "window": 4, "crop": 4,
                      "frames": 1, "starttime": 1, "shutter": 1, "framelength": 1,
                      "eyesep": 1, "outfile": 1, "filter": 0}
# The words that start a statement (or an object's transform or texture): where skipping
# what wgshade does not draw stops.
STATEMENT_WORDS = set(PRIMITIVES) | set(TRANSFORMS) | set(RAY_TRACER_OPTIONS) | {
    "end", "light", "surface", "name", "texture", "eyep", "lookp", "up", "fov", "screen",
    "resolution", "define", "applysurf", "background", "projection", "shading", "specpower",
    "normalise", "viewer", "interpolation", "tessellation", "normals", "crease", "maxdepth",
    "cutoff", "sample", "gamma", "model", "fresnel", "radiosity"}
FUNCTIONS = {"sin": math.sin, "cos": math.cos, "tan": math.tan, "asin": math.asin,
             "acos": math.acos, "atan": math.atan, "sqrt": math.sqrt, "abs": abs,
             "exp": math.exp, "log": math.log, "floor": math.floor, "ceil": math.ceil,
             "dtor": math.radians, "rtod": math.degrees}
NAMED_CONSTANTS = {"PI": math.pi, "pi": math.pi}
# Rayshade's DefaultSurface (surfdef.c), for objects given no surface: the API's Material().
DEFAULT_SURFACE = Material(name="default")
# A surface statement starts from Rayshade's SurfaceCreate(): black, specpow 15.
NEW_SURFACE = Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0), specpow=15.0)
# Rayshade adds no highlight where specpow is below this (shade.c's EPSILON).
RAYSHADE_EPSILON = 1e-5


@dataclass(eq=False)
class _Solid:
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
    solid: _Solid | None = None
    leaf: int = -1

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
class _State:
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
    shadow_token: Token | None = None   # the first light that casts shadows
    reflect_token: Token | None = None  # the first surface that reflects
    transp_token: Token | None = None   # the first surface that lets light through
    csg_token: Token | None = None      # the first CSG intersect or difference
    warned: set[str] = field(default_factory=set)
    averaged_normals: bool = False
    crease: float | None = None   # degrees; None: the notes' plain averaging


class _Parser:
    def __init__(self, tokens: list[Token], file: str, tessellation: Tessellation | None) -> None:
        self.tokens = tokens
        self.position = 0
        self.file = file
        # The caller's tessellation (a command-line flag) overrides the file's statements.
        self.tessellation = tessellation if tessellation is not None else Tessellation()
        self.tessellation_fixed = tessellation is not None
        self.state = _State()
        self.depth = 0

    # ----- tokens

    def peek(self, offset: int = 0) -> Token | None:
        index = self.position + offset
        return self.tokens[index] if index < len(self.tokens) else None

    def next(self, what: str) -> Token:
        token = self.peek()
        if token is None:
            raise ParseError(None, f"unexpected end of file, expected {what}", self.file)
        self.position += 1
        return token

    def warn_once(self, kind: str, token: Token, message: str) -> None:
        if kind not in self.state.warned:
            self.state.warned.add(kind)
            warnings.warn(f"{token.where()}: {message}", SceneFileWarning, stacklevel=2)

    def at_number(self) -> bool:
        token = self.peek()
        if token is None:
            return False
        if token.kind == "number" or token.text in ("(", "-", "+"):
            return True
        return token.kind == "word" and (token.text in self.state.defines
                                         or token.text in NAMED_CONSTANTS)

    def word(self, what: str) -> Token:
        token = self.next(what)
        if token.kind != "word":
            raise ParseError(token, f"expected {what}, got {token.text!r}")
        return token

    # ----- numbers and expressions

    def number(self, what: str = "a number") -> float:
        token = self.peek()
        if token is None:
            raise ParseError(None, f"unexpected end of file, expected {what}", self.file)
        value = self._unary(what)
        if not math.isfinite(value):
            raise ParseError(token, f"{what} is not a finite number")
        return value

    def numbers(self, count: int, what: str) -> list[float]:
        return [self.number(what) for _ in range(count)]

    def vector(self, what: str) -> np.ndarray:
        return np.array(self.numbers(3, what))

    def _primary(self, what: str) -> float:
        token = self.next(what)
        if token.kind == "number":
            return float(token.text)
        if token.text == "(":
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise ParseError(token, "expression nested too deeply")
            value = self._expression(what)
            self.depth -= 1
            closing = self.next("')'")
            if closing.text != ")":
                raise ParseError(closing, f"expected ')', got {closing.text!r}")
            return value
        if token.kind == "word":
            if token.text in self.state.defines:
                return self.state.defines[token.text]
            if token.text in NAMED_CONSTANTS:
                return NAMED_CONSTANTS[token.text]
            if token.text in FUNCTIONS and self.peek() is not None and self.peek().text == "(":
                argument = self._primary(what)
                try:
                    return float(FUNCTIONS[token.text](argument))
                except (ValueError, OverflowError):
                    raise ParseError(token, f"{token.text}({argument}) is undefined") from None
        raise ParseError(token, f"expected {what}, got {token.text!r}")

    def _unary(self, what: str) -> float:
        token = self.peek()
        if token is not None and token.text in ("-", "+"):
            self.position += 1
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise ParseError(token, "expression nested too deeply")
            value = self._unary(what)
            self.depth -= 1
            return -value if token.text == "-" else value
        return self._primary(what)

    def _power(self, what: str) -> float:
        base = self._unary(what)
        token = self.peek()
        if token is not None and token.text == "^":
            self.position += 1
            exponent = self._power(what)
            try:
                return float(math.pow(base, exponent))
            except (ValueError, OverflowError):
                raise ParseError(token, f"{base} ^ {exponent} is undefined") from None
        return base

    def _term(self, what: str) -> float:
        value = self._power(what)
        while (token := self.peek()) is not None and token.text in ("*", "/", "%"):
            self.position += 1
            right = self._power(what)
            if token.text == "*":
                value *= right
            elif right == 0:
                raise ParseError(token, "division by zero")
            else:
                value = value / right if token.text == "/" else math.fmod(value, right)
        return value

    def _expression(self, what: str) -> float:
        value = self._term(what)
        while (token := self.peek()) is not None and token.text in ("+", "-"):
            self.position += 1
            right = self._term(what)
            value = value + right if token.text == "+" else value - right
        return value

    # ----- statements

    def parse(self) -> _State:
        while self.peek() is not None:
            self.statement()
        return self.state

    def statement(self) -> None:
        token = self.word("a keyword")
        try:
            self._statement(token)
        except ParseError:
            raise
        except InputError as error:  # a value the model refuses: named by its statement
            raise ParseError(token, str(error)) from None

    def _statement(self, token: Token) -> None:
        keyword = token.text
        state = self.state
        if keyword in ("eyep", "lookp", "up"):
            state.camera[{"eyep": "eye", "lookp": "look", "up": "up"}[keyword]] = \
                tuple(self.vector(f"{keyword} coordinates"))
        elif keyword == "fov":
            state.fov_token = token
            state.camera["fov"] = self.angle("field of view")
            if self.at_number():
                state.camera["vfov"] = self.angle("vertical field of view")
        elif keyword in ("screen", "resolution"):
            width, height = self.numbers(2, "screen size")
            if width != int(width) or height != int(height) or width < 1 or height < 1:
                raise ParseError(token, f"screen size must be whole numbers >= 1, got "
                                        f"{width:g} {height:g}")
            state.camera["width"], state.camera["height"] = int(width), int(height)
        elif keyword == "projection":  # wgshade's: Rayshade's camera is a pinhole
            state.camera["projection"] = self.choice(PROJECTIONS)
            state.camera["view_height"] = None
            if state.camera["projection"] == "orthographic" and self.at_number():
                height_token = self.peek()
                state.camera["view_height"] = self.number("view height")
                if not state.camera["view_height"] > 0.0:
                    raise ParseError(height_token, "the view height must be above 0, got "
                                                   f"{state.camera['view_height']:g}")
        elif keyword == "background":
            state.background = tuple(self.vector("background colour"))
        elif keyword == "surface":
            name = self.word("a surface name")
            state.surfaces[name.text] = self.surface_properties(
                replace(NEW_SURFACE, name=name.text), name)
        elif keyword == "applysurf":
            state.current_surfaces[-1] = self.surface_spec(required=True)
        elif keyword == "light":
            self.light(token)
        elif keyword == "define":
            name = self.word("a name to define")
            state.defines[name.text] = self.number(f"the value of {name.text}")
        elif keyword == "name":
            name = self.word("an object name")
            object_token = self.word("an object")
            state.named[name.text] = self.object(object_token)
        elif keyword in PRIMITIVES:
            state.parts += self.object(token)
        elif keyword == "shading":
            state.options["mode"] = self.choice(SHADING_MODES)
        elif keyword == "specular" and self.peek() is not None and self.peek().kind == "word":
            state.options["specular"] = self.choice(SPECULAR_MODELS)
        elif keyword == "specpower":
            state.options["power"] = self.choice(POWER_MODELS)
        elif keyword == "model":      # wgshade's: the empirical or the physical model
            state.options["model"] = self.choice(ILLUMINATION_MODELS)
        elif keyword == "fresnel":
            state.options["fresnel"] = self.choice(FRESNEL_MODELS)
        elif keyword == "normalise":
            state.options["normalise"] = self.choice(NORMALISE_MODES)
        elif keyword == "viewer":
            state.options["viewer"] = self.choice(("infinite", "local"))
        elif keyword == "interpolation":
            state.options["interpolation"] = self.choice(INTERPOLATIONS)
        elif keyword == "tessellation":
            if self.peek() is not None and self.peek().text == "uv":
                self.position += 1
                given = Tessellation(sphere_grid=(self.count("slices", 3, 4096),
                                                  self.count("stacks", 2, 4096)))
            else:
                given = Tessellation(self.count("sphere subdivisions", 0, 8),
                                     self.count("segments", 3, 4096))
            if not self.tessellation_fixed:
                self.tessellation = given
        elif keyword == "normals":
            state.averaged_normals = self.choice(("averaged", "surface")) == "averaged"
        elif keyword == "crease":
            if self.peek() is not None and self.peek().text == "none":
                self.position += 1
                state.crease = None
            else:
                angle_token = self.peek()
                state.crease = self.number("crease angle (degrees)")
                if not 0.0 <= state.crease <= 180.0:
                    raise ParseError(angle_token, f"crease angle must be 0 to 180 degrees, "
                                                  f"got {state.crease:g}")
        elif keyword == "sample":     # samples per pixel side, Rayshade's
            state.options["samples"] = self.count("samples", 1, 16)
            if self.peek() is not None and self.peek().text in ("jitter", "nojitter"):
                state.options["jitter"] = self.next("jitter").text == "jitter"
        elif keyword == "gamma":      # wgshade's: the output gamma
            gamma_token = self.peek()
            state.options["gamma"] = self.number("gamma")
            if not state.options["gamma"] > 0.0:
                raise ParseError(gamma_token, f"gamma must be above 0, got "
                                              f"{state.options['gamma']:g}")
        elif keyword == "radiosity":  # wgshade's: radiosity [PATCHSIZE]
            state.options["radiosity"] = True
            if self.at_number():
                size_token = self.peek()
                state.options["patch_size"] = self.number("patch size")
                if state.options["patch_size"] <= 0.0:
                    raise ParseError(size_token, "patch size must be above 0")
        elif keyword == "maxdepth":   # the trace mode's ray tree
            state.options["maxdepth"] = self.count("maxdepth", 0, 30)
        elif keyword == "cutoff":     # one value or R G B, as Rayshade's Intensity
            values = [self.number("cutoff value")]
            if self.at_number():
                values += self.numbers(2, "cutoff value")
            state.options["cutoff"] = tuple(values * 3 if len(values) == 1 else values)
        elif keyword in RAY_TRACER_OPTIONS:
            if keyword == "outfile":
                self.next("a file name")
            else:
                for _ in range(RAY_TRACER_OPTIONS[keyword]):
                    self.number(f"{keyword} value")
            self.warn_once(keyword, token, f"'{keyword}' is for a ray tracer; ignored")
        else:
            raise ParseError(token, f"unknown keyword {keyword!r}")

    def angle(self, what: str) -> float:
        token = self.peek()
        value = self.number(what)
        if not 0.0 < value < 180.0:
            raise ParseError(token, f"{what} must be between 0 and 180 degrees, got {value:g}")
        return value

    def count(self, what: str, low: int, high: int) -> int:
        token = self.peek()
        value = self.number(what)
        if value != int(value) or not low <= value <= high:
            raise ParseError(token, f"{what} must be a whole number from {low} to {high}")
        return int(value)

    def choice(self, allowed: tuple[str, ...]) -> str:
        token = self.word(" or ".join(allowed))
        if token.text not in allowed:
            raise ParseError(token, f"expected {' or '.join(allowed)}, got {token.text!r}")
        return token.text

    def surface_properties(self, surface: Material, start: Token) -> Material:
        values: dict[str, object] = {}
        while (token := self.peek()) is not None and (token.text in SURFACE_PROPERTIES
                                                      or token.text in SURFACE_SYNONYMS):
            self.position += 1
            if token.text in SURFACE_SYNONYMS:
                token = replace(token, text=SURFACE_SYNONYMS[token.text])
            count = SURFACE_PROPERTIES[token.text]
            numbers = self.numbers(count, f"{token.text} value")
            if token.text in ("ambient", "diffuse", "specular"):
                values[token.text] = tuple(numbers)
            elif token.text == "specpow":
                if numbers[0] < 0:
                    raise ParseError(token, "specpow must be >= 0")
                values["specpow"] = numbers[0]
            elif token.text == "reflect":
                values["reflect"] = numbers[0]
                if numbers[0] > 0 and self.state.reflect_token is None:
                    self.state.reflect_token = token
            elif token.text in ("transp", "index", "extinct"):
                values[token.text] = numbers[0]
                if token.text == "transp" and numbers[0] > 0 and self.state.transp_token is None:
                    self.state.transp_token = token
            elif token.text == "body":
                values["body"] = tuple(numbers)
            elif token.text == "translu":     # Rayshade's translucency: K, colour, stexp
                values["translucency"], values["stexp"] = numbers[0], numbers[4]
                values["translucent"] = tuple(numbers[1:4])
            elif token.text == "noshadow":
                values["shadowed"] = False
            elif token.text == "roughness":   # wgshade's physical model
                values["roughness"] = numbers[0]
            elif token.text == "conductor":
                values["conductor"] = (tuple(numbers[:3]), tuple(numbers[3:]))
            elif token.text == "emit":        # wgshade's radiosity
                values["emit"] = tuple(numbers)
        return replace(surface, **values)  # type: ignore[arg-type]

    def surface_spec(self, required: bool = False) -> Material | None:
        """An optional surface after a primitive's keyword: a name, inline properties, or a
        name followed by properties that modify a copy of it."""
        token = self.peek()
        if token is None:
            if required:
                raise ParseError(None, "expected a surface", self.file)
            return None
        if token.kind == "word" and token.text in self.state.surfaces:
            self.position += 1
            return self.surface_properties(self.state.surfaces[token.text], token)
        if token.text in SURFACE_PROPERTIES or token.text in SURFACE_SYNONYMS:
            return self.surface_properties(NEW_SURFACE, token)
        if token.text in RESERVED_WORDS and not required:
            return None
        if required or (token.kind == "word" and token.text not in self.state.named
                        and token.text not in self.state.defines
                        and token.text not in NAMED_CONSTANTS
                        and token.text not in FUNCTIONS and self._followed_by_value()):
            raise ParseError(token, f"unknown surface {token.text!r}")
        return None

    def _followed_by_value(self) -> bool:
        after = self.peek(1)
        return after is not None and (after.kind in ("number", "string") or after.text == "(")

    def light(self, token: Token) -> None:
        intensity = [self.number("light intensity")]
        while self.at_number():
            intensity.append(self.number("light intensity"))
        if len(intensity) not in (1, 3):
            raise ParseError(token, "light intensity must be one value or R G B")
        colour = tuple(intensity * 3 if len(intensity) == 1 else intensity)
        kind = self.word("a light type (ambient, point, directional, spot, extended, area)")
        if kind.text == "ambient":
            self.state.ambient = colour  # type: ignore[assignment]
            return
        if kind.text == "point":
            position = self.vector("light position")
            attenuation = (1.0, 0.0, 0.0)
            if self.peek() is not None and self.peek().text == "attenuate":
                self.position += 1
                attenuation = tuple(self.numbers(3, "attenuation coefficient"))
            self.state.lights.append(Light(colour=colour, position=tuple(position),
                                           attenuation=attenuation))
        elif kind.text == "directional":
            direction = self.vector("light direction")
            if np.linalg.norm(direction) == 0:
                raise ParseError(kind, "directional light needs a non-zero direction")
            self.state.lights.append(Light(colour=colour, direction=tuple(direction)))
        elif kind.text == "spot":
            position = self.vector("spot position")
            target = self.vector("spot target")
            power_token = self.peek()
            power = self.number("spot coefficient")
            cone = tuple(self.numbers(2, "spot angle")) if self.at_number() else None
            try:
                self.state.lights.append(Light.spot(tuple(position), tuple(target), colour,
                                                    power, cone))
            except InputError as error:
                raise ParseError(power_token or kind, str(error)) from None
        elif kind.text == "extended":
            self.number("extended light radius")
            position = self.vector("light position")
            self.warn_once("extended", kind, "extended lights are drawn as point lights at "
                                             "their centre")
            self.state.lights.append(Light(colour=colour, position=tuple(position)))
        elif kind.text == "area":
            corner = self.vector("area light corner")
            u = self.vector("area light edge")
            self.number("area light samples")
            v = self.vector("area light edge")
            self.number("area light samples")
            self.warn_once("area", kind, "area lights are drawn as point lights at their centre")
            self.state.lights.append(Light(colour=colour,
                                           position=tuple(corner + (u + v) / 2.0)))
        else:
            raise ParseError(kind, f"unknown light type {kind.text!r}")
        if self.peek() is not None and self.peek().text == "noshadow":
            self.position += 1
            self.state.lights[-1] = replace(self.state.lights[-1], shadows=False)
        elif self.state.shadow_token is None:
            self.state.shadow_token = token

    # ----- objects

    def object(self, token: Token) -> list[Part]:
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise ParseError(token, f"objects nested more than {MAX_NESTING} deep")
        keyword = token.text
        if keyword == "object":
            surface = self.surface_spec() or self.state.current_surfaces[-1]
            name = self.word("an object name")
            if name.text not in self.state.named:
                raise ParseError(name, f"unknown object {name.text!r}")
            parts = _placed_anew([part.with_surface(surface)
                                  for part in self.state.named[name.text]])
        elif keyword in CONTAINERS:
            parts = self.container(token, self.surface_spec())
        else:
            surface = self.surface_spec() or self.state.current_surfaces[-1]
            parts = self.primitive(token, surface)
        self.depth -= 1
        return self.transforms(parts)

    def primitive(self, token: Token, surface: Material | None) -> list[Part]:
        keyword = token.text
        tess = self.tessellation
        try:
            if keyword == "sphere":
                radius = self.number("sphere radius")
                centre = self.vector("sphere centre")
                if tess.sphere_grid is not None:
                    mesh = primitives.uv_sphere(radius, centre, *tess.sphere_grid)
                else:
                    mesh = primitives.sphere(radius, centre, tess.sphere_subdivisions)
            elif keyword == "box":
                mesh = primitives.box(self.vector("box corner"), self.vector("box corner"))
            elif keyword == "cylinder":
                radius = self.number("cylinder radius")
                mesh = primitives.cylinder(radius, self.vector("cylinder base"),
                                           self.vector("cylinder apex"), tess.segments)
            elif keyword == "cone":
                base_radius = self.number("cone base radius")
                base = self.vector("cone base")
                apex_radius = self.number("cone apex radius")
                mesh = primitives.cone(base_radius, base, apex_radius, self.vector("cone apex"),
                                       tess.segments)
            elif keyword == "disc":
                radius = self.number("disc radius")
                mesh = primitives.disc(radius, self.vector("disc centre"),
                                       self.vector("disc normal"), tess.segments)
            elif keyword == "torus":
                swept = self.number("torus swept radius")
                tube = self.number("torus tube radius")
                mesh = primitives.torus(swept, tube, self.vector("torus centre"),
                                        self.vector("torus normal"), tess.segments)
            elif keyword == "triangle":
                mesh = self.triangle(token)
            elif keyword in ("poly", "polygon"):
                points = []
                while self.at_number():
                    points.append(self.vector("polygon vertex"))
                mesh = primitives.polygon(np.array(points))
            elif keyword == "plane":
                point, normal = self.vector("plane point"), self.vector("plane normal")
                if np.linalg.norm(normal) == 0:
                    raise InputError("plane normal must not be zero")
                return [Part(None, surface, (point, normal))]
            elif keyword == "mesh":
                mesh = self.mesh_file()
            elif keyword == "triangles":
                mesh = self.triangle_list(token)
            elif keyword == "blob":
                threshold = self.number("blob threshold")
                balls = []
                while self.at_number():
                    balls.append([self.number("metaball strength"),
                                  self.number("metaball radius"),
                                  *self.vector("metaball centre")])
                mesh = primitives.blob(threshold, np.array(balls), tess.segments)
            else:  # heightfield
                self.warn_once(keyword, token, f"'{keyword}' cannot be rasterised; skipped")
                self.skip_to_keyword()
                return []
        except ParseError:
            raise
        except InputError as error:
            raise ParseError(token, str(error)) from None
        return [Part(mesh, surface)]

    def triangle(self, token: Token) -> Mesh:
        values = []
        while self.at_number() and len(values) < 18:
            values.append(self.number("triangle coordinate"))
        if len(values) == 9:
            return Mesh(np.array(values).reshape(3, 3), np.array([[0, 1, 2]]), name="triangle")
        if len(values) == 18:
            data = np.array(values).reshape(3, 2, 3)
            return Mesh(data[:, 0], np.array([[0, 1, 2]]), data[:, 1], name="triangle")
        raise ParseError(token, f"triangle needs 9 numbers (V1 V2 V3) or 18 (V1 N1 V2 N2 V3 "
                                f"N3), got {len(values)}")

    def mesh_file(self) -> Mesh:
        token = self.next("a mesh file name")
        name = token.text[1:-1] if token.kind == "string" else token.text
        path = os.path.join(os.path.dirname(token.file), name)
        try:
            return load_mesh_file(path)
        except InputError as error:
            raise ParseError(token, str(error)) from None

    def triangle_list(self, start: Token) -> Mesh:
        """The notes' inline list: v X Y Z, n X Y Z (the normal of the vertex before it),
        t I J K (0-based), closed by end."""
        vertices: list[np.ndarray] = []
        normals: dict[int, np.ndarray] = {}
        faces: list[list[int]] = []
        while True:
            token = self.next("v, n, t or end")
            if token.text == "end":
                break
            if token.text == "v":
                vertices.append(self.vector("vertex"))
            elif token.text == "n":
                if not vertices:
                    raise ParseError(token, "a normal must follow its vertex")
                normals[len(vertices) - 1] = self.vector("normal")
            elif token.text == "t":
                indices = []
                for _ in range(3):
                    index_token = self.peek()
                    value = self.number("vertex index")
                    if value != int(value) or not 0 <= value < len(vertices):
                        raise ParseError(index_token, f"vertex index {value:g} out of range "
                                                      f"0..{len(vertices) - 1}")
                    indices.append(int(value))
                faces.append(indices)
            else:
                raise ParseError(token, f"expected v, n, t or end, got {token.text!r}")
        if not faces:
            raise ParseError(start, "triangles block has no triangles")
        vertex_array = np.array(vertices)
        normal_array = None
        if len(normals) == len(vertices):
            normal_array = np.array([normals[i] for i in range(len(vertices))])
        elif normals:
            self.warn_once("partial-normals", start, "some vertices have no normal: all normals "
                                                     "are averaged from the faces instead")
        try:
            return Mesh(vertex_array, np.array(faces), normal_array, name="triangles")
        except InputError as error:
            raise ParseError(start, str(error)) from None

    def container(self, token: Token, surface: Material | None) -> list[Part]:
        """A list, grid or CSG block: objects, and (as in Rayshade's grammar) surface
        definitions, applysurf and named objects, whose applysurf holds to the block's end.
        Its parts with no surface take the block's, or the surface current after it."""
        if token.text == "grid":
            self.numbers(3, "grid size")
        if token.text in ("intersect", "difference") and self.state.csg_token is None:
            self.state.csg_token = token
        outer, self.state.parts = self.state.parts, []
        self.state.current_surfaces.append(None)
        operands: list[list[Part]] = []   # each statement's objects
        while True:
            inner = self.peek()
            if inner is None:
                raise ParseError(token, f"'{token.text}' block has no matching 'end'")
            if inner.text == "end":
                self.position += 1
                break
            if inner.text not in PRIMITIVES and inner.text not in BLOCK_STATEMENTS:
                raise ParseError(inner, f"expected an object or 'end', got {inner.text!r}")
            before = len(self.state.parts)
            self.statement()  # objects are added to state.parts
            if len(self.state.parts) > before:
                operands.append(self.state.parts[before:])
        self.state.current_surfaces.pop()
        parts, self.state.parts = self.state.parts, outer
        if token.text in CSG_OPERATIONS:
            parts = self.solid(token, operands)
        surface = surface or self.state.current_surfaces[-1]
        return [part.with_surface(surface) for part in parts]

    def solid(self, token: Token, operands: list[list[Part]]) -> list[Part]:
        """A CSG block's objects, made the leaves of one solid: each statement in it one
        operand (a solid of its own, or the union of the objects it holds)."""
        if len(operands) < 2:
            if not operands:
                return []
            raise ParseError(token, f"CSG '{token.text}' needs at least two objects")
        parts: list[Part] = []
        shapes: list[int | Csg] = []
        for operand in operands:
            pieces: list[int | _Solid] = []
            inner: dict[_Solid, dict[int, int]] = {}   # an inner solid's leaves, renumbered
            for part in operand:
                if part.solid is None:
                    pieces.append(len(parts))
                else:
                    if part.solid not in inner:
                        inner[part.solid] = {}
                        pieces.append(part.solid)
                    inner[part.solid][part.leaf] = len(parts)
                parts.append(part)
            shaped = [piece.shape.renumbered(inner[piece]) if isinstance(piece, _Solid)
                      else piece for piece in pieces]
            shapes.append(shaped[0] if len(shaped) == 1 else Csg("union", tuple(shaped)))
        if len(parts) > MAX_CSG_OBJECTS:
            raise ParseError(token, f"CSG '{token.text}' of {len(parts)} objects; at most "
                                    f"{MAX_CSG_OBJECTS} are supported")
        solid = _Solid(Csg(token.text, tuple(shapes)))  # type: ignore[arg-type]
        return [replace(part, solid=solid, leaf=leaf) for leaf, part in enumerate(parts)]

    def skip_to_keyword(self) -> None:
        """Past what a skipped object holds (its transforms too), to the next statement."""
        while (token := self.peek()) is not None and (
                token.text not in STATEMENT_WORDS or token.text in TRANSFORMS + ("texture",)):
            self.position += 1

    def transforms(self, parts: list[Part]) -> list[Part]:
        """The transforms written after an object, applied to it. As in Rayshade's grammar,
        those written after a `texture` belong to that texture (which is not drawn)."""
        matrix = np.eye(4)
        textured = False
        while (token := self.peek()) is not None and token.text in TRANSFORMS + ("texture",):
            self.position += 1
            step = np.eye(4)
            if token.text == "translate":
                step[:3, 3] = self.vector("translation")
            elif token.text == "scale":
                factors = self.vector("scale factors")
                if np.any(factors == 0):
                    raise ParseError(token, "scale factors must not be zero")
                step[:3, :3] = np.diag(factors)
            elif token.text == "rotate":
                axis = self.vector("rotation axis")
                angle = math.radians(self.number("rotation angle"))
                if np.linalg.norm(axis) == 0:
                    raise ParseError(token, "rotation axis must not be zero")
                step[:3, :3] = _rotation(axis / np.linalg.norm(axis), angle)
            elif token.text == "transform":
                values = self.numbers(9, "transform value")
                step[:3, :3] = np.array(values).reshape(3, 3).T  # Rayshade: row vectors
                if self.at_number():
                    step[:3, 3] = self.vector("transform translation")
                if abs(np.linalg.det(step[:3, :3])) < 1e-12:
                    raise ParseError(token, "transform matrix is singular")
            else:
                self.warn_once("texture", token, "textures are not rendered")
                self.skip_texture_arguments()
                textured = True
                continue
            if not textured:
                matrix = step @ matrix
        if np.array_equal(matrix, np.eye(4)):
            return parts
        moved = []
        for part in parts:
            if part.plane is not None:
                point, normal = part.plane
                moved.append(replace(part, plane=(
                    matrix[:3, :3] @ point + matrix[:3, 3],
                    np.linalg.inv(matrix[:3, :3]).T @ normal)))
            else:
                assert part.mesh is not None
                moved.append(replace(part, mesh=transformed(part.mesh, matrix)))
        return moved

    def skip_texture_arguments(self) -> None:
        """A texture's name and arguments, whatever they are (numbers, words, file names
        quoted or not), up to the next statement, transform or texture."""
        self.next("a texture name")
        while (token := self.peek()) is not None and token.text not in STATEMENT_WORDS:
            self.position += 1


def _placed_anew(parts: list[Part]) -> list[Part]:
    """A named object's parts placed once more: each CSG solid among them a solid of its own."""
    fresh: dict[_Solid, _Solid] = {}
    return [part if part.solid is None else
            replace(part, solid=fresh.setdefault(part.solid, _Solid(part.solid.shape)))
            for part in parts]


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    return np.array([
        [c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
        [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
        [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)],
    ])


KEEP_FILE_CREASE = "file"


def parse_scene(text: str, file: str = "<scene>",
                tessellation: Tessellation | None = None,
                crease: float | None | str = KEEP_FILE_CREASE,
                mode: str | None = None) -> Scene:
    """A Scene from the text of a .ray file (`file` names it in errors, and anchors includes).
    A `tessellation` or `crease` (degrees, or None for none) given here overrides the file's
    own statement; `mode`, the shading mode it will be drawn in where not the file's own,
    only tells what to warn of."""
    state = _Parser(tokenize(text, file), file, tessellation).parse()
    if crease != KEEP_FILE_CREASE:
        state.crease = crease  # type: ignore[assignment]
    try:
        camera = Camera(**state.camera)  # type: ignore[arg-type]
    except InputError as error:
        where = state.fov_token.where() if state.fov_token is not None else file
        raise InputError(f"{where}: {error}") from None
    meshes = [part.mesh for part in state.parts if part.mesh is not None]
    low, high = (np.min([mesh.vertices.min(axis=0) for mesh in meshes], axis=0),
                 np.max([mesh.vertices.max(axis=0) for mesh in meshes], axis=0)) \
        if meshes else (np.zeros(3), np.zeros(3))
    reach = float(np.linalg.norm(high - low) + np.linalg.norm(np.subtract(camera.eye, low)))
    objects = []
    for part in state.parts:
        if part.plane is not None:
            mesh = primitives.plane(*part.plane, 1000.0 * max(reach, 1.0))
        else:
            assert part.mesh is not None
            mesh = part.mesh
        if state.averaged_normals or (mesh.normals is None and state.crease is not None):
            # the notes' interpolated normals (not the surface's own), within the crease angle
            mesh = mesh.with_normals(None, state.crease)
        objects.append(Object(mesh, rayshade_surface(part.surface or DEFAULT_SURFACE)))
    leaves: dict[_Solid, dict[int, int]] = {}   # each solid's leaves' objects
    for index, part in enumerate(state.parts):
        if part.solid is not None:
            leaves.setdefault(part.solid, {})[part.leaf] = index
    solids = [solid.shape.renumbered(mapping) for solid, mapping in leaves.items()]
    # Rayshade's default light where a scene has none, but for radiosity with emitters,
    # which light the scene themselves
    lit_by_emitters = state.options.get("radiosity") and any(
        max(obj.material.emit) > 0.0 for obj in objects)
    lights = state.lights or ([] if lit_by_emitters else [Light.directional((1.0, -1.0, 1.0))])
    drawn_in = mode or state.options.get("mode", "phong")
    if drawn_in != "trace" and state.reflect_token is not None:
        warnings.warn(f"{state.reflect_token.where()}: 'reflect' is drawn in the trace mode "
                      "only (a rasteriser casts no reflected rays)", SceneFileWarning,
                      stacklevel=2)
    if drawn_in != "trace" and state.transp_token is not None:
        warnings.warn(f"{state.transp_token.where()}: 'transp' (transparency and refraction) "
                      "is drawn in the trace mode only", SceneFileWarning, stacklevel=2)
    if drawn_in != "trace" and state.csg_token is not None:
        warnings.warn(f"{state.csg_token.where()}: CSG '{state.csg_token.text}' is drawn "
                      "exactly in the trace mode only; the raster modes draw the union of its "
                      "objects", SceneFileWarning, stacklevel=2)
    if drawn_in != "trace" and len(objects) >= 2 and any(light.shadows for light in lights) \
            and not state.options.get("radiosity"):
        where = state.shadow_token.where() if state.shadow_token is not None else file
        warnings.warn(f"{where}: shadows are drawn in the trace mode only (a rasteriser casts "
                      "no shadow rays; 'noshadow' after a light turns its shadows off)",
                      SceneFileWarning, stacklevel=2)
    try:
        options = RenderOptions(**state.options)  # type: ignore[arg-type]
    except InputError as error:
        raise InputError(f"{file}: {error}") from None
    return Scene(objects=objects, lights=lights, camera=camera, ambient=state.ambient,
                 background=state.background, options=options, solids=solids)


def rayshade_surface(surface: Material) -> Material:
    """The material as Rayshade shades it: no highlight at all where specpow is (nearly) 0,
    where the API's cos^0 would add the whole specular colour wherever the cosine is > 0."""
    if surface.specpow < RAYSHADE_EPSILON:
        return replace(surface, specular=(0.0, 0.0, 0.0))
    return surface


def load_scene(path: str, tessellation: Tessellation | None = None,
               crease: float | None | str = KEEP_FILE_CREASE, mode: str | None = None) -> Scene:
    """A Scene from a .ray file."""
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, not a scene file")
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such scene file")
    try:
        with open(path, encoding="utf-8", errors="replace") as stream:
            text = stream.read()
    except OSError as error:
        raise InputError(f"{path}: cannot read scene file ({error.strerror})") from None
    return parse_scene(text, path, tessellation, crease, mode)
