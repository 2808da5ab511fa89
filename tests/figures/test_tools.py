"""The figure tools: sheets, animations, profiles and curves, measured."""

from __future__ import annotations

import os
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest
from paths import SCENES

from wgshade.figures.demo import p0_profile, scene_file
from wgshade.figures.sheets import TITLE_HEIGHT, title_strip
from wgshade.figures.tools import (
    check_animation_path,
    compare,
    orbit,
    profile,
    profile_csv,
    variants,
    write_animation,
)
from wgshade.scene.errors import InputError


def _panels(sheet: np.ndarray, width: int, count: int, gap: int = 4) -> list[np.ndarray]:
    return [sheet[TITLE_HEIGHT:, k * (width + gap):k * (width + gap) + width]
            for k in range(count)]


@pytest.mark.parametrize("vary", [None, "specular", "power", "normalise", "interpolation"])
def test_a_sheets_panels_are_the_single_renders(renderer, vary):
    scene = scene_file("four_modes.ray")
    scene.camera = scene.camera.with_size(64, 64)
    panels = variants(vary)
    sheet = compare(scene, panels, renderer)
    assert sheet.shape == (TITLE_HEIGHT + 64, len(panels) * 64 + (len(panels) - 1) * 4, 4)
    for panel, (_, options) in zip(_panels(sheet, 64, len(panels)), panels):
        assert np.array_equal(panel, renderer.render(scene, **options))
    # and the titles are drawn: dark text on the white strip
    assert sheet[:TITLE_HEIGHT, :64, :3].min() < 128


def test_a_variation_shows_each_value_of_its_setting():
    """`compare --vary power` left out the table, `--vary interpolation` the scan line."""
    from wgshade.scene.options import (
        INTERPOLATIONS,
        NORMALISE_MODES,
        POWER_MODELS,
        SPECULAR_MODELS,
    )

    # (a sheet is one picture: normalise sequence is frame normalisation there)
    single = tuple(mode for mode in NORMALISE_MODES if mode != "sequence")
    for vary, values in (("specular", SPECULAR_MODELS), ("power", POWER_MODELS),
                         ("normalise", single), ("interpolation", INTERPOLATIONS)):
        assert sorted(options[vary] for _, options in variants(vary)) == sorted(values), vary


def test_variants_across_modes_and_bad_names():
    assert [options["mode"] for _, options in variants("specular", ["flat", "phong"])] == \
        ["flat", "flat", "phong", "phong"]
    with pytest.raises(InputError):
        variants("colour")


def _highlight(frame: np.ndarray) -> np.ndarray:
    brightness = frame[..., :3].astype(int).sum(axis=-1)
    return np.array(np.unravel_index(np.argmax(brightness), brightness.shape))


@pytest.mark.parametrize("what", ["light", "eye"])
def test_an_animation_has_its_frames_and_the_highlight_moves(renderer, what, tmp_path):
    scene = scene_file("four_modes.ray")
    scene.camera = scene.camera.with_size(96, 96)
    scenes = orbit(scene, 12, what)
    path = tmp_path / "anim.gif"
    assert write_animation(str(path), renderer.frames(scenes), fps=10) == 12
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 12
    spots = np.array([_highlight(frame) for frame in frames])
    assert np.linalg.norm(spots - spots[0], axis=1).max() > 10
    first = renderer.render(scenes[0])
    assert np.abs(frames[0][..., :3].astype(int) - first[..., :3].astype(int)).mean() < 8


def test_orbiting_brings_the_light_back_round():
    scene = scene_file("four_modes.ray")
    scenes = orbit(scene, 4, "light")
    start = np.asarray(scene.lights[0].position)
    half = np.asarray(scenes[2].lights[0].position)
    look = np.asarray(scene.camera.look)
    assert np.linalg.norm(half - look) == pytest.approx(np.linalg.norm(start - look))
    assert np.dot(half - look, start - look) < 0
    with pytest.raises(InputError):
        orbit(scene, 0, "light")


def test_profile_csv_is_the_image_row(renderer):
    scene = scene_file("four_modes.ray")
    row = scene.camera.height // 2
    profiles = profile(scene, row, ["flat", "gouraud"], renderer)
    lines = profile_csv(profiles).strip().splitlines()
    assert lines[0].startswith("x,flat_r,flat_g,flat_b,flat_intensity,gouraud_r")
    table = np.array([[float(cell) for cell in line.split(",")] for line in lines[1:]])
    image = renderer.render(scene, mode="gouraud")
    assert np.array_equal(table[:, 5:8].astype(int), image[row, :, :3].astype(int))
    flat = renderer.render(scene, mode="flat")
    assert np.array_equal(table[:, 1:4].astype(int), flat[row, :, :3].astype(int))
    with pytest.raises(InputError):
        profile(scene, scene.camera.height, ["flat"], renderer)


def test_mach_band_profile_steps_in_flat_and_ramps_in_gouraud(renderer):
    scene = scene_file("four_modes.ray")
    row = scene.camera.height // 2
    values = {mode: line.astype(int).mean(axis=1)
              for mode, line in profile(scene, row, ["flat", "gouraud"], renderer).items()}
    covered = values["flat"] > 0
    flat_steps = np.abs(np.diff(values["flat"][covered]))
    gouraud_steps = np.abs(np.diff(values["gouraud"][covered]))
    # Constant shading: flat runs with jumps between; Gouraud: small steps everywhere.
    assert (flat_steps == 0).mean() > 0.8 and flat_steps.max() > 5
    assert gouraud_steps.max() < flat_steps.max() and (gouraud_steps == 0).mean() < 0.8


def test_the_p0_figure_shows_phong_keeping_the_highlight(renderer):
    values = p0_profile(scene_file("p0_triangle.ray"), renderer)
    gouraud, phong = values["gouraud"], values["phong"]
    assert abs(gouraud[0] - phong[0]) <= 6
    quarter = len(gouraud) // 4
    assert phong[quarter] < gouraud[quarter] - 40


def test_mp4_without_the_plugin_says_what_to_install(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(InputError, match="wgshade\\[video\\]"):
        check_animation_path(str(tmp_path / "a.mp4"))
    with pytest.raises(InputError, match="unsupported output format"):
        check_animation_path(str(tmp_path / "a.avi"))


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "wgshade", *args], capture_output=True,
                          text=True, timeout=300)


def test_cli_animate_profile_curves(tmp_path):
    scene = os.path.join(SCENES, "four_modes.ray")
    gif = tmp_path / "a.gif"
    result = _run("animate", scene, "-o", str(gif), "--frames", "6", "--size", "64x64",
                  "--orbit-light", "--normalise", "sequence")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no progress bar when stderr is not a terminal
    assert iio.imread(gif, index=None).shape[:3] == (6, 64, 64)
    plot, csv = tmp_path / "p.png", tmp_path / "p.csv"
    result = _run("profile", scene, "--row", "100", "-o", str(plot), "--csv", str(csv))
    assert result.returncode == 0, result.stderr
    assert iio.imread(plot).shape[0] > 100 and len(csv.read_text().splitlines()) == 321
    curves = tmp_path / "c.png"
    assert _run("curves", "-o", str(curves)).returncode == 0 and curves.stat().st_size > 1000
    result = _run("profile", scene, "--row", "999", "-o", str(plot))
    assert result.returncode == 2 and "row 999" in result.stderr


def _at_quad_points(image: np.ndarray, scene) -> np.ndarray:
    """Pixel values at fixed points of the orientation quad (in its own plane y = 0)."""
    u, v = np.meshgrid(np.linspace(-0.7, 0.7, 8), np.linspace(-0.7, 0.7, 8))
    points = np.stack([u.ravel(), np.zeros(u.size), v.ravel()], axis=1)
    pixels = np.floor(scene.camera.project(points)).astype(int)
    return image[pixels[:, 1], pixels[:, 0], :3].astype(int)


def test_scan_line_gouraud_depends_on_orientation_and_triangles_do_not(renderer):
    from wgshade.figures.demo import turn_in_picture

    quad = scene_file("orientation.ray")
    spread = {}
    for interpolation in ("scanline", "perspective"):
        samples = []
        for angle in (0, 30, 60):
            turned = turn_in_picture(quad, angle)
            image = renderer.render(turned, interpolation=interpolation)
            samples.append(_at_quad_points(image, turned))
        spread[interpolation] = max(np.abs(s - samples[0]).max() for s in samples[1:])
    assert spread["perspective"] <= 2          # triangles: the same wherever they point
    assert spread["scanline"] >= 8             # the notes' problem 4


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
def test_scan_line_interpolation_of_triangles_is_screen_space(renderer, mode):
    scene = scene_file("four_modes.ray")
    scanline = renderer.render(scene, mode=mode, interpolation="scanline")
    screen = renderer.render(scene, mode=mode, interpolation="screen")
    covered = screen[..., :3].max(axis=-1) > 0
    assert covered.sum() > 1000
    assert np.abs(scanline.astype(int) - screen.astype(int))[covered].max() <= 1


def test_render_imports_none_of_the_figure_tools(tmp_path):
    scene = os.path.join(SCENES, "p0_triangle.ray")
    result = subprocess.run([sys.executable, "-X", "importtime", "-m", "wgshade", "render", scene,
                             "-o", str(tmp_path / "p.png")], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    imported = {line.rsplit("|", 1)[-1].strip() for line in result.stderr.splitlines()
                if line.startswith("import time:")}
    assert not imported & {"matplotlib", "tqdm", "wgshade.figures.tools", "wgshade.figures.demo"}
    assert "wgpu" in imported  # the check sees imports at all


def test_a_long_title_is_shrunk_to_fit_its_panel() -> None:
    strip = title_strip(256, "normals from the implicit surface, 792 polygons")
    ink = strip[..., :3].min(axis=-1) < 128
    columns = np.flatnonzero(ink.any(axis=0))
    assert columns.size > 100, "the title is drawn"
    assert columns[0] > 0 and columns[-1] < 255, "no letter is cut off at the panel's edges"
