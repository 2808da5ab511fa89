"""wgshade: the classic illumination and shading models, rendered headlessly on CPU Vulkan."""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any

from wgshade.framing import frame
from wgshade.scene import (
    ATTENUATION_PRESETS,
    MESH_FILE_CREASE,
    Camera,
    Csg,
    InputError,
    Light,
    Material,
    Mesh,
    Object,
    RenderOptions,
    Scene,
)

if TYPE_CHECKING:
    import numpy as np

    from wgshade.renderer import Renderer

__version__ = "0.1.0"

__all__ = [
    "ATTENUATION_PRESETS", "Camera", "Csg", "InputError", "Light", "Material", "Mesh", "Object",
    "Renderer", "RenderOptions", "Scene", "frame", "load_camera", "load_objects", "render",
    "default_renderer", "show", "explore", "__version__"]


def __getattr__(name: str) -> Any:
    if name == "Renderer":  # imported lazily: it brings in wgpu
        from wgshade.renderer import Renderer

        return Renderer
    raise AttributeError(f"module 'wgshade' has no attribute {name!r}")


def load_camera(path: str) -> Camera:
    """A calibrated pinhole Camera from a JSON file of intrinsics and a pose (see
    wgshade.cameras.load_camera)."""
    from wgshade.cameras import load_camera as load

    return load(path)


def load_objects(path: str, crease: float | None = MESH_FILE_CREASE) -> list[Object]:
    """A mesh file as objects, each part in its own material from the file (OBJ's MTL, glTF's
    metallic-roughness, one vertex or face colour), parts sharing a material as one object;
    normals averaged within `crease` degrees where the file has none. wgshade.frame() frames
    and lights them; `wgshade render FILE` does both."""
    from wgshade.geometry import load_mesh_objects

    return load_mesh_objects(path, crease)


_renderer: Renderer | None = None
_renderer_lock = threading.Lock()


def default_renderer() -> Renderer:
    """The process-wide Renderer that `render` uses. Threads may share it: their frames take
    turns on the device."""
    global _renderer
    with _renderer_lock:
        if _renderer is None:
            from wgshade.renderer import Renderer

            _renderer = Renderer()
        return _renderer


def render(scene: Scene, size: tuple[int, int] | None = None, **options: Any) -> np.ndarray:
    """Render `scene` to an (H, W, 4) uint8 array. Keyword options override scene.options,
    e.g. render(scene, mode="gouraud", specular="blinn", power="approx"); outputs=(...)
    returns a dict of the arrays named (see Renderer.render)."""
    return default_renderer().render(scene, size=size, **options)


def show(subject: Any, **options: Any) -> Any:
    """A picture a notebook displays: of a rendered array, or of a Scene or a scene or mesh
    file rendered with `options` (see wgshade.notebook)."""
    from wgshade.notebook import show as shown

    return shown(subject, **options)


def explore(subject: Any, size: tuple[int, int] | None = None) -> Any:
    """The explorer of a Scene or a file as notebook widgets (needs wgshade[notebook])."""
    from wgshade.notebook import explore as explorer

    return explorer(subject, size)
