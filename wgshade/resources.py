"""Files shipped with the package: the shaders (wgsl/) and the scenes (scenes/).

From a wheel they are package data inside the package (wgshade/wgsl, wgshade/scenes); in a
source tree (an editable install too) they sit at the top of the repository.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent
_SOURCE_TREE = _PACKAGE.parent


def packaged_folder(folder: str) -> Path:
    """The shipped `folder` ("wgsl" or "scenes"). (Not through importlib.resources: the folders
    are namespace packages, whose files() is no path.)"""
    installed = _PACKAGE / folder
    return installed if installed.is_dir() else _SOURCE_TREE / folder


def packaged_file(folder: str, name: str) -> Path:
    """The path of `name` in the shipped `folder` ("wgsl" or "scenes")."""
    return packaged_folder(folder) / name
