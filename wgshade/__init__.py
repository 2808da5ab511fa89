"""wgshade: the classic illumination and shading models, rendered headlessly on CPU Vulkan."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from wgshade.formats.rayfile import load_scene, parse_scene
from wgshade.formats.rayshade.language import Tessellation
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.geometry.framing import frame
from wgshade.geometry.primitives import box, cone, cylinder, disc, icosphere, torus, uv_sphere
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError, SceneWarning
from wgshade.scene.lights import ATTENUATION_PRESETS, Light
from wgshade.scene.materials import BRASS, Material
from wgshade.scene.objects import MESH_FILE_CREASE, Csg, Mesh, Object, Scene
from wgshade.scene.options import RenderOptions
from wgshade.version import __version__

if TYPE_CHECKING:
    import numpy as np

    from wgshade.renderer import Renderer


__all__ = [
    # the scene
    "ATTENUATION_PRESETS", "BRASS", "Camera", "Csg", "Light", "Material", "Mesh", "Object",
    "RenderOptions", "Scene", "InputError", "SceneWarning", "SceneFileWarning",
    # meshes: Rayshade's primitives tessellated, and mesh files
    "box", "cone", "cylinder", "disc", "icosphere", "torus", "uv_sphere", "load_mesh",
    "load_objects", "mesh_from_trimesh",
    # scene files and cameras
    "Tessellation", "load_scene", "parse_scene", "load_camera", "frame",
    # rendering
    "Renderer", "default_renderer", "render", "show", "explore", "__version__"]


def __getattr__(name: str) -> Any:
    if name in ("Renderer", "default_renderer"):  # imported lazily: they bring in wgpu
        from wgshade import renderer

        return getattr(renderer, name)
    raise AttributeError(f"module 'wgshade' has no attribute {name!r}")


def load_camera(path: str) -> Camera:
    """A calibrated pinhole Camera from a JSON file of intrinsics and a pose (see
    wgshade.formats.cameras.load_camera)."""
    from wgshade.formats.cameras import load_camera as load

    return load(path)


def load_mesh(path: str, crease: float | None = MESH_FILE_CREASE) -> Mesh:
    """A mesh file as one Mesh (all its parts merged). Where the file has no normals they are
    averaged within `crease` degrees: a bare file's cube keeps its edges, a sphere stays smooth
    (None: averaged across every edge, as the notes do)."""
    from wgshade.formats.meshes import load_mesh_file

    return load_mesh_file(path, crease)


def mesh_from_trimesh(mesh: Any, name: str = "") -> Mesh:
    """A trimesh.Trimesh as a Mesh, with its vertex normals where trimesh has them."""
    from wgshade.formats.meshes import mesh_from_trimesh as converted

    return converted(mesh, name)


def load_objects(path: str, crease: float | None = MESH_FILE_CREASE) -> list[Object]:
    """A mesh file as objects, each part in its own material from the file (OBJ's MTL, glTF's
    metallic-roughness, one vertex or face colour), parts sharing a material as one object;
    normals averaged within `crease` degrees where the file has none. wgshade.frame() frames
    and lights them; `wgshade render FILE` does both."""
    from wgshade.formats.meshes import load_mesh_objects

    return load_mesh_objects(path, crease)


def render(scene: Scene, size: tuple[int, int] | None = None, **options: Any) -> np.ndarray:
    """Render `scene` to an (H, W, 4) uint8 array. Keyword options override scene.options,
    e.g. render(scene, mode="gouraud", specular="blinn", power="approx"); outputs=(...)
    returns a dict of the arrays named (see Renderer.render)."""
    from wgshade.renderer import default_renderer

    return default_renderer().render(scene, size=size, **options)


def show(subject: Any, **options: Any) -> Any:
    """A picture a notebook displays: of a rendered array, or of a Scene or a scene or mesh
    file rendered with `options` (see wgshade.serve.notebook)."""
    from wgshade.serve.notebook import show as shown

    return shown(subject, **options)


def explore(subject: Any, size: tuple[int, int] | None = None) -> Any:
    """The explorer of a Scene or a file as notebook widgets (needs wgshade[notebook])."""
    from wgshade.serve.notebook import explore as explorer

    return explorer(subject, size)
