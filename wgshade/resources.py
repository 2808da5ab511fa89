"""Files shipped with the package: the shaders (wgsl/) and the scenes (scenes/).

From a wheel they are package data (wgshade/wgsl, wgshade/scenes); in a source tree they sit at
the top of the repository.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

_SOURCE_TREE = Path(__file__).resolve().parent.parent


def packaged_folder(folder: str) -> Path:
    """The shipped `folder` ("wgsl" or "scenes")."""
    try:
        path = Path(str(resources.files(f"wgshade.{folder}")))
        if path.is_dir():
            return path
    except ModuleNotFoundError:
        pass
    return _SOURCE_TREE / folder


def packaged_file(folder: str, name: str) -> Path:
    """The path of `name` in the shipped `folder` ("wgsl" or "scenes")."""
    return packaged_folder(folder) / name
