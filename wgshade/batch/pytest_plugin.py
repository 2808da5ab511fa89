"""wgshade's pytest plugin (entry point pytest11): golden-picture tests.

    def test_brass(golden_picture):
        golden_picture.check("brass", "scenes/brass.ray", mode="gouraud", size=(128, 128))

    @pytest.mark.wgshade_golden(max_diff=1, max_fraction=0.001)
    def test_lit(golden_picture):
        golden_picture.check("lit", my_scene)          # a Scene, a scene or mesh path,
        golden_picture.check("array", picture)          # or a rendered (H, W, 3|4) array

The approved picture is `golden/NAME.png` beside the test file (the marker's `folder`
changes that), and a scene or mesh path is read beside the test file too. A test runs all
its checks when approved pictures are missing, and fails at its end naming them all. `pytest --wgshade-update` approves what is rendered; a failure writes the
approved, new and difference pictures to the report folder (`--wgshade-report`, default
`wgshade-report` under the root directory) with a `report.html` of every failure.
"""

from __future__ import annotations

import os
import re
from typing import Any

import pytest

_renderer: Any = None   # one Renderer for the session, made when first needed


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("wgshade", "golden pictures")
    group.addoption("--wgshade-update", action="store_true", default=False,
                    help="approve: write the pictures the tests render as the golden ones")
    group.addoption("--wgshade-report", metavar="DIR", default=None,
                    help="where failing pictures and report.html go (default: "
                         "wgshade-report under the root directory)")


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers", "wgshade_golden(max_diff=0, max_fraction=0.0, min_ssim=None, "
                   "folder='golden'): the tolerance and folder of the test's golden pictures")
    config.stash[_FAILURES] = []


_FAILURES = pytest.StashKey[list]()
_PICTURES = pytest.StashKey["GoldenPictures"]()   # the test's fixture, for its missing ones


class GoldenPictures:
    """The `golden_picture` fixture: renders and compares with approved pictures."""

    def __init__(self, request: pytest.FixtureRequest) -> None:
        marker = request.node.get_closest_marker("wgshade_golden")
        self._settings: dict[str, Any] = dict(marker.kwargs) if marker is not None else {}
        self._here = os.path.dirname(str(request.path))
        self._folder = os.path.join(self._here, self._settings.pop("folder", "golden"))
        self._config = request.config
        self._test = re.sub(r"[^A-Za-z0-9._-]+", "_", request.node.name)
        self.missing: list[str] = []   # the approved pictures the checks found missing
        request.node.stash[_PICTURES] = self

    def render(self, subject: Any, **options: Any) -> Any:
        """A picture from an array (as it is), a Scene, or a scene or mesh file's path
        (relative to the test file's folder)."""
        import numpy as np

        if isinstance(subject, np.ndarray):
            return subject
        global _renderer
        from wgshade.renderer import Renderer

        if _renderer is None:
            _renderer = Renderer()
        if isinstance(subject, (str, os.PathLike)):
            from wgshade.inputs.flags import parse_render
            from wgshade.inputs.load import load_input

            path = os.path.join(self._here, os.fspath(subject))
            subject = load_input(parse_render([path], path))
        size = options.pop("size", None)
        return _renderer.render(subject, size=size, **options)

    def check(self, name: str, subject: Any, *, max_diff: int | None = None,
              max_fraction: float | None = None, min_ssim: float | None = None,
              **options: Any) -> Any:
        """Render `subject` (render's options as keywords) and compare it with golden
        NAME.png; fails the test beyond the tolerance. Returns the comparison, or None where
        there is no approved picture (the test fails at its end, naming every one missing)."""
        from wgshade.batch.golden import Failure, Tolerance, compare_pictures, read_picture
        from wgshade.formats.images import encode_image, write_bytes_atomically

        given = {"max_diff": max_diff, "max_fraction": max_fraction, "min_ssim": min_ssim}
        tolerance = Tolerance(**{**{key: value for key, value in self._settings.items()
                                    if key in given},
                                 **{key: value for key, value in given.items()
                                    if value is not None}})
        picture = self.render(subject, **options)
        path = os.path.join(self._folder, name + ".png")
        if self._config.getoption("wgshade_update"):
            os.makedirs(self._folder, exist_ok=True)
            write_bytes_atomically(path, encode_image(picture, ".png"))
            return None
        if not os.path.isfile(path):
            self._report(Failure(_missing(name), None, picture))
            self.missing.append(path)
            return None
        comparison = compare_pictures(read_picture(path), picture, tolerance, name)
        if not comparison.passed:
            self._report(Failure(comparison, read_picture(path), picture))
            pytest.fail(f"{name}: {comparison.reason} (approved {path}; see "
                        f"{os.path.join(self._report_folder(), 'report.html')})",
                        pytrace=False)
        return comparison

    def missing_message(self) -> str:
        some = len(self.missing) > 1
        return (f"no approved picture {', '.join(self.missing)}: look at the new "
                f"{'ones' if some else 'one'} in {self._report_folder()} and approve "
                f"{'them' if some else 'it'} with pytest --wgshade-update")

    def _report_folder(self) -> str:
        chosen = self._config.getoption("wgshade_report")
        return chosen or os.path.join(str(self._config.rootpath), "wgshade-report")

    def _report(self, failure: Any) -> None:
        from dataclasses import replace

        from wgshade.batch.golden import difference_picture
        from wgshade.formats.images import encode_image, write_bytes_atomically

        folder = self._report_folder()
        os.makedirs(folder, exist_ok=True)
        stem = os.path.join(folder, f"{self._test}-{failure.comparison.name}")
        pictures = {"new": failure.new, "approved": failure.approved}
        if failure.new is not None and failure.approved is not None:
            pictures["difference"] = difference_picture(failure.approved, failure.new)
        for kind, picture in pictures.items():
            if picture is not None:
                write_bytes_atomically(f"{stem}.{kind}.png", encode_image(picture, ".png"))
        named = replace(failure, comparison=replace(
            failure.comparison, name=f"{self._test}: {failure.comparison.name}"))
        self._config.stash[_FAILURES].append(named)


def _missing(name: str) -> Any:
    from wgshade.batch.golden import Comparison

    return Comparison(name, False, "new, with no approved picture")


@pytest.fixture
def golden_picture(request: pytest.FixtureRequest) -> GoldenPictures:
    return GoldenPictures(request)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item: pytest.Item) -> Any:
    """A test whose checks found approved pictures missing fails once they have all run."""
    result = yield
    pictures = item.stash.get(_PICTURES, None)
    if pictures is not None and pictures.missing:
        pytest.fail(pictures.missing_message(), pytrace=False)
    return result


def pytest_sessionfinish(session: pytest.Session) -> None:
    failures = session.config.stash.get(_FAILURES, [])
    if not failures:
        return
    from wgshade.batch.golden import write_report

    chosen = session.config.getoption("wgshade_report")
    folder = chosen or os.path.join(str(session.config.rootpath), "wgshade-report")
    write_report(os.path.join(folder, "report.html"), failures)
