"""wgshade in Jupyter: pictures that display as pictures, and the explorer as widgets.

`wgshade.show(picture_or_scene)` wraps a rendered array (or renders a Scene or a file first)
in a Picture, which a notebook shows as a PNG; `wgshade.render` still returns the array.
`wgshade.explore(scene_or_path)` gives the explorer's settings as ipywidgets under the
picture (`pip install 'wgshade[notebook]'`), driving the same Explorer as `wgshade serve`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from wgshade.scene.errors import InputError
from wgshade.scene.objects import Scene
from wgshade.serve.explorer import SETTINGS

GAMMA = SETTINGS["gamma"]

PANE_SETTINGS = ("mode", "compare", "specular", "power", "model", "fresnel", "viewer",
                 "interpolation",
                 "normalise", "polygons", "preset")
# (low, high, step): gamma's the range its refusal names
SLIDERS = {"gamma": (GAMMA.low, GAMMA.high, 0.05), "fov": (5.0, 120.0, 0.5),
           "specpow": (0.0, 200.0, 1.0)}
COLOURS = ("light_colour", "ambient", "diffuse", "specular_colour")


class Picture:
    """A rendered picture that a notebook displays; np.asarray(picture) is the array."""

    def __init__(self, image: np.ndarray) -> None:
        self.image = np.asarray(image)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return self.image if dtype is None else self.image.astype(dtype)

    def _repr_png_(self) -> bytes:
        from wgshade.formats.images import encode_fast_png

        return encode_fast_png(self.image)

    def __repr__(self) -> str:
        height, width = self.image.shape[:2]
        return f"<wgshade picture {width}x{height}>"


def show(subject: Any, **options: Any) -> Picture:
    """A Picture of an array, or of a Scene or scene or mesh file rendered with `options`."""
    if isinstance(subject, np.ndarray):
        return Picture(subject)
    from wgshade.renderer import default_renderer

    if isinstance(subject, str):
        from wgshade.serve.explorer import _loaded

        subject = _loaded(subject)
    if not isinstance(subject, Scene):
        raise InputError(f"show() takes a picture, a Scene or a file path, not "
                         f"{type(subject).__name__}")
    return Picture(default_renderer().render(subject, **options))


def _hex(rgb: list[float]) -> str:
    return "#" + "".join(f"{round(min(max(v, 0.0), 1.0) * 255):02x}" for v in rgb)


def _rgb(text: str) -> list[float]:
    return [int(text[i:i + 2], 16) / 255 for i in (1, 3, 5)]


class ExplorerWidget:
    """The explorer's settings as widgets, the picture of each pane above them."""

    def __init__(self, explorer: Any) -> None:
        try:
            import ipywidgets as widgets
        except ImportError:
            raise InputError("explore() needs ipywidgets: pip install 'wgshade[notebook]'"
                             ) from None
        self.explorer = explorer
        self.error = widgets.HTML()
        self.images = widgets.HBox()
        self.controls: dict[str, Any] = {}
        state = explorer.state
        for name in PANE_SETTINGS:
            self.controls[name] = widgets.Dropdown(options=list(SETTINGS[name].values),
                                                   value=state[name], description=name)
        for name, (low, high, step) in SLIDERS.items():
            self.controls[name] = widgets.FloatSlider(value=state[name], min=low, max=high,
                                                      step=step, description=name)
        reach = 4.0 * max(1.0, float(np.linalg.norm(np.subtract(state["eye"], state["look"]))))
        for axis, label in enumerate("xyz"):
            self.controls[f"light.{label}"] = widgets.FloatSlider(
                value=state["light"][axis], min=-reach, max=reach, step=reach / 200,
                description=f"light {label}")
        for name in COLOURS:
            self.controls[name] = widgets.ColorPicker(value=_hex(state[name]),
                                                      description=name.replace("_", " "))
        for control in self.controls.values():
            control.observe(self._changed, names="value")
        self.widget = widgets.VBox([self.images, widgets.HBox([
            widgets.VBox([self.controls[name] for name in PANE_SETTINGS]),
            widgets.VBox([self.controls[name] for name in (*SLIDERS, "light.x", "light.y",
                                                           "light.z", *COLOURS)])]),
            self.error])
        self.refresh()

    def _changed(self, change: dict[str, Any]) -> None:
        name = next(key for key, control in self.controls.items() if control is change["owner"])
        value = change["new"]
        if name.startswith("light."):
            light = list(self.explorer.state["light"])
            light["xyz".index(name[-1])] = value
            name, value = "light", light
        elif name in COLOURS:
            value = _rgb(value)
        self.set(**{name: value})

    def set(self, **settings: Any) -> None:
        """Change settings (as the controls do) and show the new pictures."""
        try:
            self.explorer.update(settings)
        except InputError as error:
            self.error.value = f"<span style='color:#c62828'>{error}</span>"
            return
        self.error.value = ""
        self.refresh()

    def refresh(self) -> None:
        import ipywidgets as widgets

        from wgshade.formats.images import encode_fast_png

        panes = self.explorer.render()
        if len(self.images.children) != len(panes):
            self.images.children = [widgets.Image(format="png") for _ in panes]
        for image, (_, picture) in zip(self.images.children, panes):
            image.value = encode_fast_png(picture)

    def _ipython_display_(self) -> None:
        from IPython.display import display

        display(self.widget)


def explore(subject: Any, size: tuple[int, int] | None = None) -> ExplorerWidget:
    """The explorer of a Scene or a scene or mesh file, as notebook widgets."""
    from wgshade.renderer import default_renderer
    from wgshade.serve.explorer import Explorer

    return ExplorerWidget(Explorer(subject, default_renderer(), size=size))
