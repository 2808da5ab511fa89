"""The wheel ships what the source tree holds: every package, every shader and scene, the page."""

from __future__ import annotations

import glob
import os

try:
    import tomllib
except ImportError:   # Python 3.10
    import tomli as tomllib

from paths import ROOT


def _project() -> dict:
    with open(os.path.join(ROOT, "pyproject.toml"), "rb") as stream:
        return tomllib.load(stream)


def test_every_package_of_the_source_tree_is_listed_for_the_wheel():
    """A package left out installs from the source tree (editable) but not from the wheel that
    CI and users install: `import wgshade` then fails."""
    listed = set(_project()["tool"]["setuptools"]["packages"])
    found = {os.path.relpath(os.path.dirname(path), ROOT).replace(os.sep, ".")
             for path in glob.glob(os.path.join(ROOT, "wgshade", "**", "__init__.py"),
                                   recursive=True)}
    assert found - listed == set(), "packages not shipped: " + ", ".join(sorted(found - listed))
    assert listed - found == {"wgshade.wgsl", "wgshade.scenes"}, listed - found


def test_the_package_data_globs_take_every_shader_scene_and_page_file():
    setuptools = _project()["tool"]["setuptools"]
    data, folders = setuptools["package-data"], setuptools["package-dir"]
    for package, suffix in (("wgshade.wgsl", ".wgsl"), ("wgshade.scenes", ".ray")):
        root = os.path.join(ROOT, folders[package])
        files = {os.path.relpath(path, root) for path in glob.glob(
            os.path.join(root, "**", "*" + suffix), recursive=True)}
        taken = {os.path.relpath(path, root) for pattern in data[package]
                 for path in glob.glob(os.path.join(root, pattern))}
        assert files and files == taken, files ^ taken
    web = os.path.join(ROOT, "wgshade", "serve")
    pages = {os.path.relpath(path, web) for path in glob.glob(os.path.join(web, "web", "*"))}
    shipped = {os.path.relpath(path, web) for pattern in data["wgshade.serve"]
               for path in glob.glob(os.path.join(web, pattern))}
    assert pages and pages == shipped, pages ^ shipped


def test_no_two_test_modules_share_a_name():
    """pytest imports test modules by their file names (the test folders are not packages):
    two of one name stop the whole collection, and CI runs no test."""
    names = [os.path.basename(path)
             for path in glob.glob(os.path.join(ROOT, "tests", "**", "test_*.py"), recursive=True)]
    assert len(names) == len(set(names)), sorted({name for name in names
                                                  if names.count(name) > 1})
