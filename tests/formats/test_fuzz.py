"""Hostile scene files: every input parses, or fails with wgshade's own one-line error.

WGSHADE_FUZZ_EXAMPLES sets the number of cases of each test (CI: the default; the long run in
the README: 100000).
"""

from __future__ import annotations

import glob
import os
import re
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paths import SCENES as SCENE_FOLDER

from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.tokens import tokenize
from wgshade.scene.errors import InputError

EXAMPLES = int(os.environ.get("WGSHADE_FUZZ_EXAMPLES", "2500"))
FUZZ = settings(max_examples=EXAMPLES, deadline=2000, derandomize=os.environ.get("WGSHADE_FUZZ_RANDOM") is None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
SCENES = sorted(glob.glob(os.path.join(SCENE_FOLDER, "*.ray")))
WHERE = re.compile(r"^fuzz\.ray(:\d+:\d+)?: \S")

VOCABULARY = ["surface", "ambient", "diffuse", "specular", "specpow", "reflect", "transp",
              "light", "point", "directional", "spot", "area", "extended", "attenuate", "eyep",
              "lookp", "up", "fov", "screen", "background", "sphere", "triangle", "poly",
              "plane", "box", "cylinder", "cone", "disc", "torus", "mesh", "triangles", "v",
              "n", "t", "end", "list", "grid", "name", "object", "translate", "scale",
              "rotate", "transform", "define", "applysurf", "texture", "union", "difference",
              "shading", "phong", "gouraud", "blinn", "normalise", "max", "viewer", "infinite",
              "tessellation", "uv", "normals", "averaged", "(", ")", "+", "-", "*", "/", "^",
              "%", "#include", "#define", "/*", "*/", '"x.obj"', "0", "1", "-1", "0.5", "1e30",
              "1e-30", "3", "1e999", "nan", "X", "red", "sin", "sqrt", "PI", "\n"]


def check(text: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            parse_scene(text, "fuzz.ray")
        except InputError as error:
            message = str(error)
            assert "\n" not in message and WHERE.match(message), message


@FUZZ
@given(st.lists(st.sampled_from(VOCABULARY), max_size=60))
def test_random_token_streams(words):
    check(" ".join(words))


def _scene_tokens() -> list[list[str]]:
    return [open(path).read().split() for path in SCENES]


@FUZZ
@given(st.data())
def test_mutated_valid_scenes(data):
    words = list(data.draw(st.sampled_from(_scene_tokens())))
    for _ in range(data.draw(st.integers(1, 6))):
        where = data.draw(st.integers(0, len(words)))
        action = data.draw(st.sampled_from(["drop", "repeat", "insert", "swap"]))
        if action == "drop" and where < len(words):
            del words[where]
        elif action == "repeat" and where < len(words):
            words.insert(where, words[where])
        elif action == "insert":
            words.insert(where, data.draw(st.sampled_from(VOCABULARY)))
        elif action == "swap" and where + 1 < len(words):
            words[where], words[where + 1] = words[where + 1], words[where]
    check(" ".join(words))


@FUZZ
@given(st.text(max_size=200))
def test_arbitrary_text(text):
    check(text)


def test_deep_nesting_and_self_inclusion_are_refused(tmp_path):
    (tmp_path / "self.ray").write_text('#include "self.ray"\n')
    from wgshade.formats.rayfile import load_scene

    with pytest.raises(InputError, match="cycle"):
        load_scene(str(tmp_path / "self.ray"))
    with pytest.raises(InputError, match="nested"):
        parse_scene("name a list " * 200 + "sphere 1 0 0 0" + " end" * 200)
    assert len(tokenize("1 " * 1000, "big.ray")) == 1000


RENDER_EXAMPLES = max(EXAMPLES // 25, 20)


@settings(max_examples=RENDER_EXAMPLES, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.data())
def test_what_parses_renders(renderer, data):
    """Mutated scenes that parse are rendered: a picture or wgshade's own error, never a crash."""
    words = list(data.draw(st.sampled_from(_scene_tokens())))
    for _ in range(data.draw(st.integers(0, 3))):
        where = data.draw(st.integers(0, max(len(words) - 1, 0)))
        words[where] = data.draw(st.sampled_from(["0", "1", "-1", "0.5", "3", "1e30", "1e-30"]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            scene = parse_scene(" ".join(words), "fuzz.ray")
        except InputError:
            return
        mode = data.draw(st.sampled_from(["wireframe", "flat", "gouraud", "phong"]))
        try:
            image = renderer.render(scene, size=(24, 16), mode=mode)
        except InputError as error:
            assert "\n" not in str(error)
            return
    assert image.shape == (16, 24, 4) and image.dtype.name == "uint8"
