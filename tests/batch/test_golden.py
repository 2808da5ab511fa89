"""Golden pictures: the comparison's measures, `wgshade check` and its report, and the pytest
plugin's fixture and marker."""

from __future__ import annotations

import os
import shutil

import imageio.v3 as iio
import numpy as np
import pytest
from paths import SCENES

from wgshade.batch.golden import (
    SSIM_WINDOW,
    Tolerance,
    compare_pictures,
    difference_picture,
    structural_similarity,
)
from wgshade.cli import main


def naive_ssim(first: np.ndarray, second: np.ndarray) -> float:
    """SSIM by its definition, window by window (sample variances, scikit-image's default)."""
    a, b = (picture[..., :3].astype(np.float64).mean(axis=2) for picture in (first, second))
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    values = []
    for y in range(a.shape[0] - SSIM_WINDOW + 1):
        for x in range(a.shape[1] - SSIM_WINDOW + 1):
            u = a[y:y + SSIM_WINDOW, x:x + SSIM_WINDOW].ravel()
            v = b[y:y + SSIM_WINDOW, x:x + SSIM_WINDOW].ravel()
            covariance = np.cov(u, v)   # ddof 1
            values.append((2 * u.mean() * v.mean() + c1) * (2 * covariance[0, 1] + c2)
                          / ((u.mean() ** 2 + v.mean() ** 2 + c1)
                             * (covariance[0, 0] + covariance[1, 1] + c2)))
    return float(np.mean(values))


def test_ssim_matches_its_definition():
    generator = np.random.default_rng(3)
    first = generator.integers(0, 256, (23, 31, 4), dtype=np.uint8)
    noisy = np.clip(first + generator.normal(0, 25, first.shape), 0, 255).astype(np.uint8)
    assert structural_similarity(first, first) == pytest.approx(1.0)
    assert structural_similarity(first, noisy) == pytest.approx(naive_ssim(first, noisy),
                                                                abs=1e-9)
    assert structural_similarity(first, noisy) < 0.95


def test_tolerance_counts_pixels_beyond_max_diff():
    approved = np.full((10, 20, 4), 100, np.uint8)
    new = approved.copy()
    new[0, :5, 1] += 3      # 5 of 200 pixels 3 levels off
    new[5, 5, 2] -= 1       # one 1 level off
    assert not compare_pictures(approved, new, Tolerance()).passed
    result = compare_pictures(approved, new, Tolerance(max_diff=1))
    assert not result.passed and result.fraction == pytest.approx(5 / 200) and result.largest == 3
    assert compare_pictures(approved, new, Tolerance(max_diff=1, max_fraction=0.025)).passed
    assert compare_pictures(approved, new, Tolerance(max_diff=3)).passed
    assert not compare_pictures(approved, new[:, :10], Tolerance(max_diff=255)).passed
    assert not compare_pictures(approved, new, Tolerance(max_diff=3, min_ssim=1.0)).passed
    difference = difference_picture(approved, new)
    assert difference[0, 0, 1] == 3 * 8 and difference[9, 9, :3].max() == 0


def test_check_passes_fails_with_a_report_and_updates(tmp_path, capsys):
    golden, new = tmp_path / "golden", tmp_path / "new"
    for folder in (golden, new):
        folder.mkdir()
    for mode in ("flat", "phong"):
        assert main(["render", os.path.join(SCENES, "four_modes.ray"), "--size", "48x32",
                     "--mode", mode, "-o", str(new / f"{mode}.png")]) == 0
        shutil.copy(new / f"{mode}.png", golden / f"{mode}.png")
    assert main(["check", str(golden), str(new)]) == 0
    changed = iio.imread(new / "phong.png")
    changed[10:12, 10:20, 0] ^= 0x40   # a deliberate change in 20 pixels
    iio.imwrite(new / "phong.png", changed)
    capsys.readouterr()
    assert main(["check", str(golden), str(new), "--max-diff", "1"]) == 1
    printed = capsys.readouterr().out
    assert "FAILED phong.png" in printed and "flat.png" not in printed.split("pictures pass")[0]
    report = (new / "report.html").read_text()
    assert "phong.png" in report and "flat.png" not in report
    assert report.count("data:image/png;base64,") == 3   # approved, new, difference
    assert main(["check", str(golden), str(new), "--max-diff", "1", "--max-fraction",
                 "0.02"]) == 0   # 20 / 1536 pixels is within 2%
    assert main(["check", str(golden), str(new), "--update"]) == 0
    assert np.array_equal(iio.imread(golden / "phong.png"), changed)
    assert main(["check", str(golden), str(new)]) == 0
    (new / "flat.png").unlink()
    assert main(["check", str(golden), str(new)]) == 1
    assert "no new picture" in capsys.readouterr().out


PLUGIN_TESTS = '''
import numpy as np
import pytest

from wgshade import Camera, Light, Material, Object, Scene, icosphere

SCENE = Scene([Object(icosphere(2), Material())], [Light.point((2, -3, 4))],
              Camera(eye=(0, -4, 0), look=(0, 0, 0), fov=40, width=40, height=30))


def brighter(picture, levels):
    return np.clip(picture.astype(int) + levels, 0, 255).astype(np.uint8)


def test_scene(golden_picture):
    golden_picture.check("sphere", SCENE, mode="gouraud")


def test_file(golden_picture):
    golden_picture.check("file", {scene!r}, size=(40, 30))


@pytest.mark.wgshade_golden(max_diff=1)
def test_marked(golden_picture):
    golden_picture.check("marked", brighter(golden_picture.render(SCENE), {marked_shift}))


def test_unmarked(golden_picture):
    golden_picture.check("unmarked", brighter(golden_picture.render(SCENE), {shift}))
'''


def test_the_pytest_plugin_approves_passes_and_fails(pytester):
    scene = os.path.abspath(os.path.join(SCENES, "brass.ray"))
    pytester.makepyfile(test_pictures=PLUGIN_TESTS.format(scene=scene, shift=0,
                                                          marked_shift=0))
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(failed=4)   # nothing approved yet
    result.stdout.fnmatch_lines(["*no approved picture*golden/sphere.png*--wgshade-update*"])
    assert (pytester.path / "wgshade-report" / "test_scene-sphere.new.png").is_file()
    pytester.runpytest_subprocess("-p", "no:cacheprovider", "--wgshade-update"
                                  ).assert_outcomes(passed=4)
    golden = pytester.path / "golden"
    assert sorted(os.listdir(golden)) == ["file.png", "marked.png", "sphere.png",
                                          "unmarked.png"]
    assert main(["render", scene, "--size", "40x30", "-o", str(pytester.path / "f.png")]) == 0
    assert np.array_equal(iio.imread(golden / "file.png"), iio.imread(pytester.path / "f.png"))
    pytester.runpytest_subprocess("-p", "no:cacheprovider").assert_outcomes(passed=4)
    # one level off: the marker's max_diff=1 lets it pass; the unmarked test fails
    pytester.makepyfile(test_pictures=PLUGIN_TESTS.format(scene=scene, shift=1,
                                                          marked_shift=1))
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    result.assert_outcomes(passed=3, failed=1)
    result.stdout.fnmatch_lines(["*unmarked*differ by more than 0 levels*report.html*"])
    report = (pytester.path / "wgshade-report" / "report.html").read_text()
    assert "test_unmarked: unmarked" in report and "test_marked" not in report
    pytester.makepyfile(test_pictures=PLUGIN_TESTS.format(scene=scene, shift=0,
                                                          marked_shift=2))
    pytester.runpytest_subprocess("-p", "no:cacheprovider").assert_outcomes(passed=3,
                                                                            failed=1)


def png_16_bit(levels: np.ndarray) -> bytes:
    """A 16-bit PNG, written by hand (Pillow writes 16-bit grey only): grey (H, W) or RGB
    (H, W, 3)."""
    import struct
    import zlib

    height, width = levels.shape[:2]
    rows = b"".join(b"\0" + levels[y].astype(">u2").tobytes() for y in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data))

    header = struct.pack(">IIBBBBB", width, height, 16, 0 if levels.ndim == 2 else 2, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows))
            + chunk(b"IEND", b""))


def test_check_compares_16_bit_pictures_at_16_bits(tmp_path, capsys):
    """Approved 1000 against new 1256 is 256 levels off, not 0 (1256 mod 256 is 232, as is
    1000): wgshade's depth and id PNGs are 16-bit (issue 36, item 12)."""
    golden, new = tmp_path / "golden", tmp_path / "new"
    for folder in (golden, new):
        folder.mkdir()
    approved = np.full((8, 9), 1000, np.uint16)
    (golden / "depth.png").write_bytes(png_16_bit(approved))
    changed = approved.copy()
    changed[2, 3] = 1256
    (new / "depth.png").write_bytes(png_16_bit(changed))
    assert main(["check", str(golden), str(new)]) == 1
    assert "largest 256" in capsys.readouterr().out
    assert main(["check", str(golden), str(new), "--max-diff", "255"]) == 1
    assert main(["check", str(golden), str(new), "--max-diff", "256"]) == 0
    report = (new / "report.html").read_text()
    assert report.count("data:image/png;base64,") == 0   # it passed
    # wgshade's own depth PNG: passes against itself, fails a quarter millimetre off
    scene = os.path.join(SCENES, "four_modes.ray")
    assert main(["render", scene, "--size", "48x32", "--depth", str(golden / "depth.png"),
                 "-o", str(tmp_path / "picture.png")]) == 0
    shutil.copy(golden / "depth.png", new / "depth.png")
    assert main(["check", str(golden), str(new), "--min-ssim", "0.9999"]) == 0
    depth = iio.imread(golden / "depth.png")
    assert depth.dtype == np.uint16 and depth.max() > 255
    drawn = np.argwhere(depth > 0)[0]
    depth[tuple(drawn)] += 256
    iio.imwrite(new / "depth.png", depth)
    capsys.readouterr()
    assert main(["check", str(golden), str(new)]) == 1
    assert "largest 256" in capsys.readouterr().out
    assert (new / "report.html").read_text().count("data:image/png;base64,") == 3
    # an 8-bit picture against a 16-bit one differs in kind; a 16-bit colour PNG, which
    # Pillow reads at 8 bits, is refused
    iio.imwrite(new / "depth.png", (depth >> 8).astype(np.uint8))
    assert main(["check", str(golden), str(new)]) == 1
    assert "8-bit, approved 16-bit" in capsys.readouterr().out
    (new / "depth.png").write_bytes(png_16_bit(np.zeros((32, 48, 3), np.uint16)))
    assert main(["check", str(golden), str(new)]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and str(new / "depth.png") in error[0] and "16-bit colour" in error[0]


def test_update_with_an_approved_picture_and_no_new_one(tmp_path, capsys):
    """`check --update` does not keep an approved picture that has no new one (the next
    check would fail again): it says what to do and writes nothing; `--update --prune`
    removes it (issue 36, item 13)."""
    golden, new = tmp_path / "golden", tmp_path / "new"
    for folder in (golden, new):
        folder.mkdir()
    gone = np.zeros((4, 5, 4), np.uint8)
    iio.imwrite(golden / "gone.png", gone)
    iio.imwrite(golden / "kept.png", gone)
    changed = np.full((4, 5, 4), 200, np.uint8)
    iio.imwrite(new / "kept.png", changed)
    assert main(["check", str(golden), str(new)]) == 1
    assert "remove it with --update --prune" in capsys.readouterr().out
    assert main(["check", str(golden), str(new), "--update"]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and str(golden / "gone.png") in error[0] and "--prune" in error[0]
    assert np.array_equal(iio.imread(golden / "kept.png"), gone)   # nothing approved
    assert main(["check", str(golden), str(new), "--prune"]) == 2   # --prune alone
    assert "give both" in capsys.readouterr().err
    assert (golden / "gone.png").exists()
    assert main(["check", str(golden), str(new), "--prune", "--update"]) == 0
    printed = capsys.readouterr()
    assert f"{golden / 'gone.png'}: removed" in printed.err
    assert sorted(os.listdir(golden)) == ["kept.png"]
    assert np.array_equal(iio.imread(golden / "kept.png"), changed)
    assert main(["check", str(golden), str(new)]) == 0


SUBFOLDER_TESTS = '''
def test_two(golden_picture):
    golden_picture.check("first", "scene.ray", size=(40, 30))
    golden_picture.check("second", "scene.ray", mode="flat", size=(40, 30))
'''


def test_the_plugin_reads_scenes_beside_the_test_and_names_every_missing_approval(pytester):
    """A scene path is read beside the test file, as golden/ is, whatever folder pytest
    runs in; a first run runs both checks and names both missing approvals (issue 36,
    item 14)."""
    folder = pytester.path / "sub"
    folder.mkdir()
    shutil.copy(os.path.join(SCENES, "four_modes.ray"), folder / "scene.ray")
    (folder / "test_sub.py").write_text(SUBFOLDER_TESTS)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", "sub")
    result.assert_outcomes(failed=1)
    both = "*no approved picture *sub/golden/first.png, *sub/golden/second.png*"
    result.stdout.fnmatch_lines([both + "--wgshade-update*"])
    report = pytester.path / "wgshade-report"
    assert {"test_two-first.new.png", "test_two-second.new.png"} <= set(os.listdir(report))
    pytester.runpytest_subprocess("-p", "no:cacheprovider", "sub", "--wgshade-update"
                                  ).assert_outcomes(passed=1)
    for name, flags in (("first", []), ("second", ["--mode", "flat"])):
        expected = str(pytester.path / f"{name}.png")
        assert main(["render", str(folder / "scene.ray"), "--size", "40x30", *flags,
                     "-o", expected]) == 0
        assert np.array_equal(iio.imread(folder / "golden" / f"{name}.png"),
                              iio.imread(expected))
    pytester.runpytest_subprocess("-p", "no:cacheprovider", "sub").assert_outcomes(passed=1)
