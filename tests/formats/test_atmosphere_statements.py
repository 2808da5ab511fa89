"""Rayshade's atmosphere statement (fog, mist, fogdeck, the air's index), print, cursurf and
filter: parsed as Rayshade's grammar (yacc.y) reads them, bad arguments one-line errors."""

from __future__ import annotations

import warnings

import pytest

from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.tokens import ParseError, SceneFileWarning
from wgshade.scene.atmosphere import Fog, Fogdeck, Mist

SPHERE = "sphere 1 0 0 0\n"


def parsed(text: str, mode: str = "trace"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        return parse_scene(SPHERE + text, "s.ray", mode=mode)


def test_atmosphere_holds_its_effects_in_order_and_applies_them_last_first():
    scene = parsed("atmosphere fog 0.5 0.5 0.5 1 1 1 mist 1 1 1 2 2 2 0.5 3\n"
                   "fogdeck 1 0.4 1 2 3 0.8 3 0.2 0.2 0.2 4 4 4\n")
    fog, mist, deck = scene.atmosphere.effects
    assert fog == Fog((0.5, 0.5, 0.5), (1, 1, 1))
    assert mist == Mist((1, 1, 1), (2, 2, 2), 0.5, 3.0)
    assert deck == Fogdeck(1.0, 0.4, (1, 2, 3), 0.8, 3, (0.2, 0.2, 0.2), (4, 4, 4))
    assert scene.atmosphere.applied == (deck, mist, fog)
    assert scene.atmosphere.index == 1.0


def test_the_airs_index_is_read_as_a_whole_number_as_rayshades_iexpr():
    assert parsed("atmosphere 2 fog 1 1 1 1 1 1\n").atmosphere.index == 2.0
    with pytest.warns(SceneFileWarning, match="whole number"):
        scene = parse_scene(SPHERE + "atmosphere 1.5\n", "s.ray", mode="trace")
    assert scene.atmosphere.index == 1.0 and scene.atmosphere.effects == ()
    with pytest.raises(ParseError, match=r"s\.ray:2:12: .*positive"):
        parsed("atmosphere 0.5 fog 1 1 1 1 1 1\n")


def test_a_later_atmosphere_replaces_the_earlier():
    scene = parsed("atmosphere fog 1 1 1 1 1 1\natmosphere mist 1 1 1 1 1 1 0 1\n")
    assert [type(effect) for effect in scene.atmosphere.effects] == [Mist]


@pytest.mark.parametrize("text, message", [
    ("atmosphere fog 1 1 1 1 1\n", r"s\.ray:\d+:\d+: .*fog transmissivity"),
    ("atmosphere fog 1 1 1 -1 1 1\n", r"s\.ray:2:12: .*transmissivity must be >= 0"),
    ("atmosphere mist 1 1 1 1 1 1 0 0\n", r"s\.ray:2:12: .*scale must not be 0"),
    ("atmosphere fogdeck 1 0.4 1 1 1 0.8 99 1 1 1 1 1 1\n", r"s\.ray:2:12: .*octaves"),
    ("fog 1 1 1 1 1 1\n", r"s\.ray:2:1: 'fog' is an effect of an atmosphere statement"),
    ("mist 1 1 1 1 1 1 0 1\n", r"s\.ray:2:1: 'mist' is an effect"),
    ("atmosphere fog 1 1 1 1 1 1 fog 1 1 1 1 1 1 fog 1 1 1 1 1 1 fog 1 1 1 1 1 1 "
     "fog 1 1 1 1 1 1\n", r"s\.ray:2:1: at most 4"),
])
def test_bad_effects_are_one_line_errors_naming_file_and_line(text, message):
    with pytest.raises(ParseError, match=message) as caught:
        parsed(text)
    assert "\n" not in str(caught.value)


def test_atmosphere_warns_in_the_modes_that_do_not_draw_it():
    with pytest.warns(SceneFileWarning, match=r"s\.ray:2:1: 'atmosphere'.*trace mode and Phong"):
        parse_scene(SPHERE + "atmosphere fog 1 1 1 1 1 1\n", "s.ray", mode="gouraud")
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneFileWarning)
        parse_scene(SPHERE + "atmosphere fog 1 1 1 1 1 1\n", "s.ray", mode="phong")


def test_print_writes_the_value_to_stderr_as_rayshade(capsys):
    parsed("define a 2\nprint (a * 3 + 0.5)\n")
    assert capsys.readouterr().err == "6.500000\n"
    with pytest.raises(ParseError, match=r"s\.ray:2:1: .*the value to print"):
        parsed("print\n")


def test_cursurf_is_the_current_surface_or_a_modified_copy_of_it():
    scene = parsed("surface red diffuse 1 0 0\napplysurf red\nsphere cursurf 1 2 0 0\n"
                   "sphere cursurf specpow 40 1 4 0 0\nsurface copy cursurf ambient 0 0 1\n"
                   "sphere copy 1 6 0 0\n")
    red, modified, copy = (obj.material for obj in scene.objects[1:])
    assert red.diffuse == (1, 0, 0) and modified.diffuse == (1, 0, 0)
    assert modified.specpow == 40 and red.specpow == 15
    assert copy.diffuse == (1, 0, 0) and copy.ambient == (0, 0, 1) and copy.name == "copy"
    default = parsed("sphere cursurf 1 2 0 0\n").objects[1].material
    assert default == parsed("").objects[0].material


@pytest.mark.parametrize("text", ["filter box\n", "filter box 2\n", "filter gauss\n",
                                  "filter gauss 1.5\n"])
def test_filter_takes_box_or_gauss_and_perhaps_a_width_and_is_ignored(text):
    with pytest.warns(SceneFileWarning, match=r"s\.ray:2:1: 'filter' is for a ray tracer"):
        scene = parse_scene(SPHERE + text + "sphere 1 2 0 0\n", "s.ray", mode="trace")
    assert len(scene.objects) == 2
    with pytest.raises(ParseError, match=r"s\.ray:2:8: expected box or gauss"):
        parsed("filter 1 1 1\n")
