"""The explorer's controller: one scene, one Renderer, and the settings a teacher moves.

`wgshade serve` (wgshade.serve.server, an Explorer a page, made by `fresh`) and the notebook's
`wgshade.explore` drive the same Explorer: they send it changed settings (`update`, every
value checked and the picture they make tried before any is taken) and show what `render`
returns. The scene is loaded once and its meshes stay uploaded; a change of
light, eye, material or option changes only uniforms. `scene_file` writes the scene as it is
now in the scene language, so that `wgshade render` draws the same picture again.
"""

from __future__ import annotations

import copy
import math
import os
import threading
import warnings
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from wgshade.scene.errors import InputError
from wgshade.scene.lights import ATTENUATION_PRESETS
from wgshade.scene.materials import BRASS, Material
from wgshade.scene.objects import Scene
from wgshade.scene.options import (
    FRESNEL_MODELS,
    ILLUMINATION_MODELS,
    INTERPOLATIONS,
    NORMALISE_MODES,
    POWER_MODELS,
    SHADING_MODES,
    SPECULAR_MODELS,
)

# The notes' spheres: each a tessellation a scene file's spheres may be cut into.
POLYGONS: dict[str, Any] = {
    "file": None,
    "uv 36x22 (792)": (36, 22),
    "uv 26x13 (338)": (26, 13),
    **{f"ico {level} ({20 * 4 ** level})": level for level in range(6)},
}
MAX_SIDE = 2048
MODES = tuple(SHADING_MODES)
NORMALISE = tuple(mode for mode in NORMALISE_MODES if mode != "sequence")   # one picture


@dataclass(frozen=True)
class Choice:
    values: tuple[Any, ...]

    def check(self, name: str, value: Any) -> Any:
        if value not in self.values:
            raise InputError(f"{name}: {value!r} is not one of {', '.join(map(str, self.values))}")
        return value


@dataclass(frozen=True)
class Number:
    low: float
    high: float
    count: int = 1        # numbers in the value (3: a point or a colour)
    whole: bool = False

    def check(self, name: str, value: Any) -> Any:
        values = value if self.count > 1 else [value]
        if not isinstance(values, (list, tuple)) or len(values) != self.count:
            raise InputError(f"{name}: expected {self.count} numbers, got {value!r}")
        checked = []
        for item in values:
            if isinstance(item, bool) or not isinstance(item, (int, float)) or \
                    not math.isfinite(item) or not self.low <= item <= self.high:
                raise InputError(f"{name}: {item!r} is not a number from {self.low:g} to "
                                 f"{self.high:g}")
            if self.whole and item != int(item):
                raise InputError(f"{name}: {item!r} is not a whole number")
            checked.append(int(item) if self.whole else float(item))
        return checked if self.count > 1 else checked[0]


COLOUR = Number(0.0, 4.0, 3)
POINT = Number(-1e6, 1e6, 3)
SETTINGS: dict[str, Choice | Number] = {
    "mode": Choice(MODES),
    "compare": Choice(("none",) + MODES),   # a second pane beside the first
    "specular": Choice(tuple(SPECULAR_MODELS)),
    "power": Choice(tuple(POWER_MODELS)),
    "model": Choice(tuple(ILLUMINATION_MODELS)),
    "fresnel": Choice(tuple(FRESNEL_MODELS)),
    "viewer": Choice(("local", "infinite")),
    "interpolation": Choice(tuple(INTERPOLATIONS)),
    "normalise": Choice(NORMALISE),
    "gamma": Number(0.2, 3.0),   # the page's and the notebook's slider
    "width": Number(16, MAX_SIDE, whole=True),
    "height": Number(16, MAX_SIDE, whole=True),
    "eye": POINT,
    "look": POINT,
    "fov": Number(1.0, 170.0),
    "light": POINT,           # the first light's position (its direction, at infinity)
    "light_colour": COLOUR,
    "attenuation": Number(0.0, 1e6, 3),
    "object": Number(0, 1e9, whole=True),   # whose material the material settings change
    "ambient": COLOUR,
    "diffuse": COLOUR,
    "specular_colour": COLOUR,
    "specpow": Number(0.0, 10000.0),
    "preset": Choice(("none",) + tuple(BRASS)),   # a brass surface for the object, at once
    "polygons": Choice(tuple(POLYGONS)),
}
MATERIAL_SETTINGS = {"ambient": "ambient", "diffuse": "diffuse", "specular_colour": "specular",
                     "specpow": "specpow"}


def _loaded(path: str, polygons: str = "file") -> Scene:
    """A scene file (its spheres cut as `polygons` says) or a mesh file, framed, as
    `wgshade render` loads it."""
    from wgshade.formats.rayfile import load_scene
    from wgshade.formats.rayshade.language import Tessellation
    from wgshade.inputs.flags import parse_render
    from wgshade.inputs.load import load_input

    grid = POLYGONS[polygons]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if grid is None or not path.lower().endswith(".ray"):
            return load_input(parse_render([path], path))
        return load_scene(path, Tessellation(sphere_subdivisions=grid) if isinstance(grid, int)
                          else Tessellation(sphere_grid=grid))


def _material_settings(material: Material) -> dict[str, Any]:
    return {"ambient": list(material.ambient), "diffuse": list(material.diffuse),
            "specular_colour": list(material.specular), "specpow": material.specpow}


class Explorer:
    """A scene and the settings applied to it; safe to share between threads."""

    def __init__(self, source: str | Scene, renderer: Any = None,
                 size: tuple[int, int] | None = None, lock: Any = None,
                 confine: str | None = None) -> None:
        """`confine`: a folder beyond which loading `source` (and its tessellations) may
        read nothing (an upload's)."""
        from wgshade.renderer import Renderer

        self.renderer = renderer if renderer is not None else Renderer()
        # the server holds it across update and render; Explorers of one renderer share it
        self.lock = lock if lock is not None else threading.RLock()
        self.path = source if isinstance(source, str) else None
        self.confine = confine
        self._cut: OrderedDict[str, Scene] = OrderedDict()   # the file's scene by polygons
        self._load(source)
        if size is not None:
            self.update({"width": size[0], "height": size[1]})
        self._first = (self.base, copy.deepcopy(self.state), dict(self.materials))

    def fresh(self) -> Explorer:
        """An Explorer of this one's scene with the settings it started with (a new page's),
        sharing its renderer, lock and loaded scenes: their meshes are uploaded once."""
        other = copy.copy(self)
        other.base, state, materials = self._first
        other.state, other.materials = copy.deepcopy(state), dict(materials)
        return other

    def _tessellated(self, polygons: str) -> Scene:
        """The file's scene with its spheres cut as `polygons` says, kept for the Explorers
        that share this one's (the same meshes, uploaded once)."""
        assert self.path is not None
        with self.lock:
            if polygons not in self._cut:
                self._cut[polygons] = self._read(self.path, polygons)
                while len(self._cut) > 3:
                    self._cut.popitem(last=False)
            self._cut.move_to_end(polygons)
            return self._cut[polygons]

    def _read(self, path: str, polygons: str = "file") -> Scene:
        from wgshade.inputs.cache import confined_reads

        if self.confine is None:
            return _loaded(path, polygons)
        with confined_reads(self.confine):   # its includes and meshes: none from elsewhere
            return _loaded(path, polygons)

    def _load(self, source: str | Scene) -> None:
        self.base = source if isinstance(source, Scene) else self._read(source)
        if isinstance(source, str):
            self._cut = OrderedDict(file=self.base)
        self.name = os.path.basename(source) if isinstance(source, str) else "scene"
        camera, options = self.base.camera, self.base.options
        light = self.base.lights[0] if self.base.lights else None
        mode = options.mode if options.mode in MODES else "phong"
        self.state: dict[str, Any] = {   # the notes' comparison to start: Gouraud beside Phong
            "mode": mode, "compare": "gouraud" if mode == "phong" else "phong",
            "specular": options.specular, "power": options.power, "viewer": options.viewer,
            "model": options.model, "fresnel": options.fresnel,
            "interpolation": options.interpolation,
            "normalise": options.normalise if options.normalise in NORMALISE else "frame",
            "gamma": options.gamma, "width": camera.width, "height": camera.height,
            "eye": list(camera.eye), "look": list(camera.look), "fov": camera.fov,
            "object": 0, "preset": "none", "polygons": "file",
            "light": list((light.position if light.position is not None else light.direction)
                          if light is not None else (0.0, 0.0, 0.0)),
            "light_colour": list(light.colour) if light is not None else [1.0, 1.0, 1.0],
            "attenuation": list(light.attenuation) if light is not None else [1.0, 0.0, 0.0],
        }
        self.materials = {index: obj.material for index, obj in enumerate(self.base.objects)}
        self.state.update(_material_settings(self.materials.get(0, Material())))

    def update(self, changes: Mapping[str, Any]) -> None:
        """Take the changed settings, all checked first and then taken together: a request
        refused for any of them changes nothing (not the tessellation, nor a material)."""
        if not isinstance(changes, Mapping):
            raise InputError("settings must be an object of name: value")
        checked = {}
        for name, value in changes.items():
            if name not in SETTINGS:
                raise InputError(f"unknown setting {name!r}")
            checked[name] = SETTINGS[name].check(name, value)
        with self.lock:
            state = {**self.state, **checked}
            base, materials = self.base, dict(self.materials)
            if state["polygons"] != self.state["polygons"] and self.path is not None:
                base = self._tessellated(state["polygons"])   # the same objects, cut anew
                if len(base.objects) != len(self.base.objects):
                    materials = {index: obj.material for index, obj in enumerate(base.objects)}
            if state["object"] >= max(len(base.objects), 1):
                raise InputError(f"object: the scene has {len(base.objects)} objects")
            if state["object"] != self.state["object"]:   # show the picked one's material
                state.update(_material_settings(materials.get(state["object"], Material())))
            elif state["preset"] != "none":
                materials[state["object"]] = BRASS[state["preset"]]
                state.update(_material_settings(BRASS[state["preset"]]))
            else:
                material = materials.get(state["object"], Material())
                materials[state["object"]] = replace(material, **{
                    field: tuple(state[name]) if isinstance(state[name], list) else state[name]
                    for name, field in MATERIAL_SETTINGS.items()})
            state["preset"] = "none"
            try:
                self._scene_from(state, base, materials)   # its camera and lights must be valid
            except InputError as error:
                raise InputError(f"these settings make no picture: {error}") from None
            self.base, self.materials, self.state = base, materials, state

    def _scene_from(self, state: dict[str, Any], base: Scene | None = None,
                    materials: dict[int, Material] | None = None) -> Scene:
        base = base if base is not None else self.base
        materials = materials if materials is not None else self.materials
        camera = replace(base.camera.with_size(state["width"], state["height"]),
                         eye=tuple(state["eye"]), look=tuple(state["look"]), fov=state["fov"],
                         vfov=None, principal=None)
        lights = list(base.lights)
        if lights:
            first = lights[0]
            if first.direction is not None:
                if not np.any(state["light"]):
                    raise InputError("a light at infinity needs a direction that is not 0")
                lights[0] = replace(first, direction=tuple(state["light"]),
                                    colour=tuple(state["light_colour"]))
            else:
                lights[0] = replace(first, position=tuple(state["light"]),
                                    colour=tuple(state["light_colour"]),
                                    attenuation=tuple(state["attenuation"]))
        objects = [replace(obj, material=materials.get(index, obj.material))
                   for index, obj in enumerate(base.objects)]
        options = replace(base.options, specular=state["specular"], power=state["power"],
                          model=state["model"], fresnel=state["fresnel"],
                          viewer=state["viewer"], interpolation=state["interpolation"],
                          normalise=state["normalise"], gamma=state["gamma"],
                          mode=state["mode"])
        return replace(base, camera=camera, lights=lights, objects=objects, options=options)

    def scene(self) -> Scene:
        """The scene with the current settings, in the first pane's mode."""
        with self.lock:
            return self._scene_from(self.state)

    def modes(self) -> list[str]:
        return [self.state["mode"]] + ([self.state["compare"]]
                                       if self.state["compare"] != "none" else [])

    def render(self) -> list[tuple[str, np.ndarray]]:
        """Each pane's mode and picture, (H, W, 4) uint8."""
        with self.lock:
            scene = self._scene_from(self.state)
            modes = self.modes()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                return [(mode, self.renderer.render(scene, mode=mode)) for mode in modes]

    def pick(self, x: int, y: int) -> int | None:
        """The object under pixel (x, y) of the picture (None for background)."""
        with self.lock:
            scene = self._scene_from(self.state)
            if not (0 <= x < scene.camera.width and 0 <= y < scene.camera.height):
                raise InputError(f"pixel ({x}, {y}) is outside the picture")
            if not self.renderer.device.primitive_index:
                return None
            outputs = self.renderer.render(scene, mode="phong", outputs=("object",))
            found = int(outputs["object"][y, x])
            return None if found < 0 else found

    def scene_file(self) -> str:
        from wgshade.formats.scene_text import scene_text

        return scene_text(self.scene(), f"{self.name} as explored in wgshade")

    def description(self) -> dict[str, Any]:
        """The settings, their choices and the camera's axes (for dragging), as JSON."""
        with self.lock:
            scene = self._scene_from(self.state)
            camera = scene.camera
            right, up, forward = camera.basis()
            return {
                "name": self.name, "state": dict(self.state),
                "choices": {name: list(setting.values) for name, setting in SETTINGS.items()
                            if isinstance(setting, Choice)},
                "objects": [obj.mesh.name or f"object {index}"
                            for index, obj in enumerate(scene.objects)],
                "light_at_infinity": bool(scene.lights and scene.lights[0].direction
                                          is not None),
                "has_light": bool(scene.lights),
                "attenuation_presets": {name: list(value) for name, value in
                                        ATTENUATION_PRESETS.items()},
                "axes": {"right": right.tolist(), "up": up.tolist(),
                         "forward": forward.tolist(), "world_up": list(camera.up)},
            }
