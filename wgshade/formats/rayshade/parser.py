"""The parser of the scene language's statements: the camera, lights, surfaces, options and
objects, into the state a Scene is made from (wgshade.formats.rayfile)."""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np

from wgshade.formats.rayshade.language import (
    ATMOSPHERIC_EFFECTS,
    DEFAULT_SURFACE,
    NEW_SURFACE,
    PRIMITIVES,
    RAY_TRACER_OPTIONS,
    ParseState,
    Tessellation,
)
from wgshade.formats.rayshade.objects import ObjectReader
from wgshade.formats.rayshade.tokens import ParseError, Token
from wgshade.scene.atmosphere import Atmosphere, Effect, Fog, Fogdeck, Mist
from wgshade.scene.camera import PROJECTIONS
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.options import (
    FRESNEL_MODELS,
    ILLUMINATION_MODELS,
    INTERPOLATIONS,
    NORMALISE_MODES,
    POWER_MODELS,
    SHADING_MODES,
    SPECULAR_MODELS,
)


class SceneParser(ObjectReader):

    # ----- statements

    def parse(self) -> ParseState:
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
            state.camera_token = token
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
        elif keyword in ("aperture", "focaldist"):   # depth of field, the trace mode's
            value_token = self.peek()
            value = self.number(keyword)
            if not (value >= 0.0 if keyword == "aperture" else value > 0.0):
                raise ParseError(value_token, f"{keyword} must be "
                                              f"{'>= 0' if keyword == 'aperture' else 'above 0'}"
                                              f", got {value:g}")
            state.camera[keyword] = value
        elif keyword == "background":
            state.background = tuple(self.vector("background colour"))
        elif keyword == "surface":
            name = self.word("a surface name")
            base = NEW_SURFACE
            if self.peek() is not None and self.peek().text == "cursurf":  # a copy of it
                self.position += 1
                base = state.current_surfaces[-1] or DEFAULT_SURFACE
            state.surfaces[name.text] = self.surface_properties(
                replace(base, name=name.text), name)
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
        elif keyword == "atmosphere":
            self.atmosphere(token)
        elif keyword in ATMOSPHERIC_EFFECTS:
            raise ParseError(token, f"{keyword!r} is an effect of an atmosphere statement: "
                                    f"atmosphere [INDEX] {keyword} ...")
        elif keyword == "print":     # Rayshade's: the value to stderr
            print(f"{self.number('the value to print'):f}", file=sys.stderr)
        elif keyword == "filter":    # filter box|gauss [WIDTH], Rayshade's pixel filter
            self.choice(("box", "gauss"))
            if self.at_number():
                self.number("filter width")
            self.warn_once(keyword, token, f"'{keyword}' is for a ray tracer; ignored")
        elif keyword in RAY_TRACER_OPTIONS:
            if keyword == "outfile":
                self.next("a file name")
            else:
                for _ in range(RAY_TRACER_OPTIONS[keyword]):
                    self.number(f"{keyword} value")
            self.warn_once(keyword, token, f"'{keyword}' is for a ray tracer; ignored")
        else:
            raise ParseError(token, f"unknown keyword {keyword!r}")

    def atmosphere(self, token: Token) -> None:
        """atmosphere [INDEX] EFFECT...: the air's index of refraction (a whole number, as
        Rayshade's IExpr reads it) and its effects, in place of any earlier statement's."""
        index = 1.0
        if self.at_number():
            index_token = self.peek()
            value = self.number("the air's index of refraction")
            index = float(int(value))
            if index <= 0.0:
                raise ParseError(index_token, f"the air's index of refraction must be "
                                              f"positive, got {value:g} (read as {index:g})")
            if index != value:
                self.warn_once("atmosphere index", index_token,
                               f"Rayshade reads the air's index as a whole number: "
                               f"{value:g} is {index:g}")
        effects: list[Effect] = []
        while self.peek() is not None and self.peek().text in ATMOSPHERIC_EFFECTS:
            effects.append(self.effect(self.word("an effect")))
        try:
            self.state.atmosphere = Atmosphere(tuple(effects), index)
        except InputError as error:
            raise ParseError(token, str(error)) from None
        self.state.atmosphere_token = token

    def effect(self, token: Token) -> Effect:
        """mist COLOUR TRANS ZERO SCALE, fog COLOUR TRANS, fogdeck ALTITUDE OFFSET SCALE
        CHAOSSCALE OCTAVES COLOUR TRANS (Rayshade's EffectType)."""
        name = token.text
        try:
            if name == "fog":
                return Fog(tuple(self.vector("fog colour")),
                           tuple(self.vector("fog transmissivity")))
            if name == "mist":
                colour, trans = self.vector("mist colour"), self.vector("mist transmissivity")
                return Mist(tuple(colour), tuple(trans), self.number("mist zero"),
                            self.number("mist scale"))
            altitude, offset = self.number("fogdeck altitude"), self.number("fogdeck offset")
            scale = tuple(self.vector("fogdeck scale"))
            chaos_scale = self.number("fogdeck chaos scale")
            octaves = int(self.number("fogdeck octaves"))
            return Fogdeck(altitude, offset, scale, chaos_scale, octaves,  # type: ignore[arg-type]
                           tuple(self.vector("fogdeck colour")),
                           tuple(self.vector("fogdeck transmissivity")))
        except InputError as error:
            if isinstance(error, ParseError):
                raise
            raise ParseError(token, str(error)) from None

    def area_lights(self, colour: tuple[float, ...]) -> list[Light]:
        """Rayshade's area light (lightdef.c): its parallelogram from the corner to the two
        edges' ends cut into usamp x vsamp cells, a point light in each with its share of the
        light: at the cell's centre, or in the trace mode at each sample's point of the cell
        (where Rayshade jitters it)."""
        corner = self.vector("area light corner")
        u_end = self.vector("area light edge")
        u_count = self.count("area light samples", 1, 64)
        v_end = self.vector("area light edge")
        v_count = self.count("area light samples", 1, 64)
        u, v = u_end - corner, v_end - corner
        if np.linalg.norm(u) == 0.0 or np.linalg.norm(v) == 0.0:
            raise ParseError(self.tokens[self.position - 1], "degenerate area light: an edge "
                             "ends at its corner")
        share = tuple(channel / (u_count * v_count) for channel in colour)
        cell = (tuple(u / u_count), tuple(v / v_count))
        return [Light(colour=share, position=tuple(corner + (i + 0.5) / u_count * u
                                                    + (j + 0.5) / v_count * v), cell=cell)
                for j in range(v_count) for i in range(u_count)]

    def light(self, token: Token) -> None:
        first = len(self.state.lights)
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
            radius_token = self.peek()
            radius = self.number("extended light radius")
            if not radius > 0.0:
                raise ParseError(radius_token, f"an extended light's radius must be above 0, "
                                               f"got {radius:g}")
            position = self.vector("light position")
            self.state.lights.append(Light(colour=colour, position=tuple(position),
                                           radius=radius))
            self.state.soft_light_token = self.state.soft_light_token or kind
        elif kind.text == "area":
            self.state.lights += self.area_lights(colour)
        else:
            raise ParseError(kind, f"unknown light type {kind.text!r}")
        if self.peek() is not None and self.peek().text == "noshadow":
            self.position += 1   # (every light of the statement: an area light's cells all)
            self.state.lights[first:] = [replace(light, shadows=False)
                                         for light in self.state.lights[first:]]
        elif self.state.shadow_token is None:
            self.state.shadow_token = token
