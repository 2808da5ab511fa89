"""Golden images: new pictures against approved ones, under a tolerance, with an HTML report.

A pixel differs when any of its channels differs by more than `max_diff` levels; a picture
passes when at most `max_fraction` of its pixels differ and, where `min_ssim` is set, its
structural similarity (SSIM, Wang et al. 2004, on the mean of r, g and b, 7x7 uniform
windows, as scikit-image computes it by default) is at least that. Levels are the pictures'
own: 0..255 for 8-bit pictures, 0..65535 for 16-bit ones (wgshade's depth and id PNGs).
"""

from __future__ import annotations

import argparse
import base64
import html
import os
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from wgshade.scene.errors import InputError

SSIM_WINDOW = 7
DIFFERENCE_SCALE = 8   # the difference picture shows |new - approved| this many times over
MAX_LEVEL = 65535      # of a 16-bit picture


@dataclass(frozen=True)
class Tolerance:
    max_diff: int = 0
    max_fraction: float = 0.0
    min_ssim: float | None = None

    def __post_init__(self) -> None:
        if not 0 <= self.max_diff <= MAX_LEVEL:
            raise InputError(f"max-diff must be 0 to {MAX_LEVEL} levels, got {self.max_diff}")
        if not 0.0 <= self.max_fraction <= 1.0:
            raise InputError(f"max-fraction must be 0 to 1, got {self.max_fraction}")
        if self.min_ssim is not None and not -1.0 <= self.min_ssim <= 1.0:
            raise InputError(f"min-ssim must be -1 to 1, got {self.min_ssim}")


@dataclass(frozen=True)
class Comparison:
    name: str
    passed: bool
    reason: str                     # why it failed, or how close it came
    largest: int | None = None      # the largest channel difference, in levels
    fraction: float | None = None   # of pixels beyond max_diff
    ssim: float | None = None


def structural_similarity(first: np.ndarray, second: np.ndarray) -> float:
    """Mean SSIM of two pictures' intensities (the mean of their colour channels, 0..255, or
    0..65535 for 16-bit pictures)."""
    a, b = (_intensity(picture) for picture in (first, second))
    peak = float(_peak(first.dtype))
    if min(a.shape) < SSIM_WINDOW:
        return 1.0 if np.array_equal(a, b) else 0.0
    count = SSIM_WINDOW * SSIM_WINDOW
    means = [_window_sums(x) / count for x in (a, b)]
    squares = [_window_sums(x * y) / count for x, y in ((a, a), (b, b), (a, b))]
    unbiased = count / (count - 1.0)
    var_a = unbiased * (squares[0] - means[0] ** 2)
    var_b = unbiased * (squares[1] - means[1] ** 2)
    covariance = unbiased * (squares[2] - means[0] * means[1])
    c1, c2 = (0.01 * peak) ** 2, (0.03 * peak) ** 2
    index = ((2 * means[0] * means[1] + c1) * (2 * covariance + c2)) / \
        ((means[0] ** 2 + means[1] ** 2 + c1) * (var_a + var_b + c2))
    return float(index.mean())


def _intensity(picture: np.ndarray) -> np.ndarray:
    picture = np.asarray(picture, np.float64)
    return picture[..., :3].mean(axis=2) if picture.ndim == 3 else picture


def _window_sums(values: np.ndarray) -> np.ndarray:
    """Sums over every whole SSIM_WINDOW x SSIM_WINDOW window (the picture's edges cropped,
    as scikit-image averages)."""
    total = np.pad(values, ((1, 0), (1, 0))).cumsum(axis=0).cumsum(axis=1)
    k = SSIM_WINDOW
    return total[k:, k:] - total[:-k, k:] - total[k:, :-k] + total[:-k, :-k]


def compare_pictures(approved: np.ndarray, new: np.ndarray, tolerance: Tolerance,
                     name: str = "") -> Comparison:
    if approved.shape[:2] != new.shape[:2]:
        return Comparison(name, False, f"size {new.shape[1]}x{new.shape[0]}, approved "
                                       f"{approved.shape[1]}x{approved.shape[0]}")
    approved, new = _rgba(approved), _rgba(new)
    if approved.dtype != new.dtype:
        return Comparison(name, False, f"{_bits(new.dtype)}-bit, approved "
                                       f"{_bits(approved.dtype)}-bit")
    difference = np.abs(approved.astype(np.int32) - new.astype(np.int32)).max(axis=2)
    largest = int(difference.max(initial=0))
    fraction = float((difference > tolerance.max_diff).mean())
    ssim = structural_similarity(approved, new) if tolerance.min_ssim is not None else None
    reasons = []
    if fraction > tolerance.max_fraction:
        reasons.append(f"{fraction:.3%} of pixels differ by more than {tolerance.max_diff} "
                       f"levels (allowed {tolerance.max_fraction:.3%}); largest {largest}")
    if ssim is not None and tolerance.min_ssim is not None and ssim < tolerance.min_ssim:
        reasons.append(f"SSIM {ssim:.4f} < {tolerance.min_ssim}")
    if reasons:
        return Comparison(name, False, "; ".join(reasons), largest, fraction, ssim)
    return Comparison(name, True, f"largest difference {largest} levels"
                      + (f", SSIM {ssim:.4f}" if ssim is not None else ""), largest, fraction,
                      ssim)


def _peak(dtype: np.dtype) -> int:
    return MAX_LEVEL if dtype == np.uint16 else 255


def _bits(dtype: np.dtype) -> int:
    return 16 if dtype == np.uint16 else 8


def _rgba(picture: np.ndarray) -> np.ndarray:
    """(H, W, 4), 16-bit pictures kept at 16 bits and the others made 8-bit; grey spread to
    r, g and b, and opaque where there is no alpha."""
    picture = np.asarray(picture)
    dtype = np.uint16 if picture.dtype == np.uint16 else np.uint8
    if picture.ndim == 2:
        picture = picture[..., None]
    if picture.shape[2] in (1, 2):   # grey, grey and alpha
        picture = np.concatenate([np.repeat(picture[..., :1], 3, axis=2), picture[..., 1:]],
                                 axis=2)
    if picture.shape[2] == 3:
        opaque = np.full(picture.shape[:2] + (1,), _peak(np.dtype(dtype)), picture.dtype)
        picture = np.concatenate([picture, opaque], axis=2)
    return picture.astype(dtype)


def _shown(picture: np.ndarray) -> np.ndarray:
    """The picture as 8-bit RGBA, to look at."""
    picture = _rgba(picture)
    if picture.dtype == np.uint16:
        return np.round(picture / (MAX_LEVEL / 255)).astype(np.uint8)
    return picture


def difference_picture(approved: np.ndarray, new: np.ndarray) -> np.ndarray:
    """|new - approved| per channel, DIFFERENCE_SCALE times over, on black (opaque), as 8-bit
    levels (a 16-bit picture's difference divided by 257)."""
    approved, new = _rgba(approved), _rgba(new)
    if approved.shape[:2] != new.shape[:2] or approved.dtype != new.dtype:
        return np.zeros(new.shape[:2] + (4,), np.uint8) + np.uint8(255)
    difference = np.abs(approved.astype(np.int32) - new.astype(np.int32)) * DIFFERENCE_SCALE
    if approved.dtype == np.uint16:
        difference = difference / (MAX_LEVEL / 255)
    picture = np.clip(difference, 0, 255).astype(np.uint8)
    picture[..., 3] = 255
    return picture


def read_picture(path: str) -> np.ndarray:
    """A picture's levels: a 16-bit grey PNG as uint16. A 16-bit colour PNG is refused, as
    Pillow reads only the top 8 bits of its channels."""
    import imageio.v3 as iio

    try:
        with open(path, "rb") as stream:
            head = stream.read(26)
        picture = None if _is_16_bit_colour_png(head) else np.asarray(iio.imread(path))
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: cannot read the picture ({error})") from None
    if picture is None:
        raise InputError(f"{path}: a 16-bit colour PNG, which check cannot read at 16 bits "
                         "(it reads 8-bit pictures and 16-bit grey ones)")
    return picture


def _is_16_bit_colour_png(head: bytes) -> bool:
    """From a file's first 26 bytes: the PNG signature, then IHDR's bit depth and colour
    type (0 grey)."""
    return head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR" and len(head) == 26 \
        and head[24] == 16 and head[25] != 0


# ----- a folder of pictures against a folder of approved ones


@dataclass
class Failure:
    comparison: Comparison
    approved: np.ndarray | None
    new: np.ndarray | None


def pictures_in(folder: str) -> list[str]:
    """The PNG files under a folder, as paths relative to it, sorted."""
    found = []
    for root, _, files in os.walk(folder):
        for file in files:
            if file.lower().endswith(".png") and not file.startswith("."):
                found.append(os.path.relpath(os.path.join(root, file), folder))
    return sorted(found)


@dataclass(frozen=True)
class Update:
    """`check --update` (approve: the new pictures that fail become the approved ones) and
    `--prune` (remove the approved pictures that have no new one); true when approving."""

    approve: bool = False
    prune: bool = False

    def __bool__(self) -> bool:
        return self.approve


class UpdateFlag(argparse.Action):
    """--update and --prune, in either order, as one Update in `update` (the value
    check_folder takes)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        super().__init__(option_strings, dest, nargs=0, default=Update(), **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: Any, option_string: str | None = None) -> None:
        flag = "prune" if option_string == "--prune" else "approve"
        setattr(namespace, self.dest, replace(getattr(namespace, self.dest), **{flag: True}))


def check_folder(golden: str, pictures: str, tolerance: Tolerance,
                 update: bool | Update = False, report: str | None = None
                 ) -> tuple[list[Comparison], list[Failure]]:
    """Every picture of `pictures` against its namesake in `golden`: the comparisons and
    failures (a picture with no approved one, an approved one with no picture, or beyond
    the tolerance). `update` approves the new ones that fail (copies them into golden); an
    approved picture with no new one is then refused unless `update` prunes it (removes it
    from golden). Nothing is written unless every picture can be read and updated."""
    chosen = update if isinstance(update, Update) else Update(approve=bool(update))
    if chosen.prune and not chosen.approve:
        raise InputError("--prune removes approved pictures with no new one as --update "
                         "approves the others: give both")
    for folder in (golden, pictures):
        if not os.path.isdir(folder) and not (chosen.approve and folder == golden):
            raise InputError(f"{folder}: no such folder")
    new_names = pictures_in(pictures)
    approved_names = pictures_in(golden) if os.path.isdir(golden) else []
    if not new_names:
        raise InputError(f"{pictures}: no PNG pictures to check")
    orphans = [os.path.join(golden, name) for name in approved_names if name not in new_names]
    if chosen.approve and orphans and not chosen.prune:
        more = f" (and {len(orphans) - 1} more)" if len(orphans) > 1 else ""
        raise InputError(f"{orphans[0]}{more}: approved, but no new picture: give it one, or "
                         "remove it with --update --prune")
    comparisons, failures = [], []
    for name in sorted(set(new_names) | set(approved_names)):
        if chosen.prune and name not in new_names:
            continue
        new_path, approved_path = os.path.join(pictures, name), os.path.join(golden, name)
        new = read_picture(new_path) if name in new_names else None
        approved = read_picture(approved_path) if name in approved_names else None
        if new is None:
            comparison = Comparison(name, False, "approved, but no new picture (remove it "
                                                 "with --update --prune)")
        elif approved is None:
            comparison = Comparison(name, False, "new, with no approved picture")
        else:
            comparison = compare_pictures(approved, new, tolerance, name)
        comparisons.append(comparison)
        if not comparison.passed:
            failures.append(Failure(comparison, approved, new))
    if chosen.approve:
        _approve(golden, pictures, [failure.comparison.name for failure in failures],
                 orphans if chosen.prune else [])
    if report is not None:
        write_report(report, failures, len(comparisons), tolerance, approved=chosen.approve)
    return comparisons, failures


def _approve(golden: str, pictures: str, names: Sequence[str], pruned: Sequence[str]) -> None:
    from wgshade.formats.images import write_bytes_atomically

    for name in names:
        approved_path = os.path.join(golden, name)
        os.makedirs(os.path.dirname(os.path.abspath(approved_path)), exist_ok=True)
        with open(os.path.join(pictures, name), "rb") as stream:
            write_bytes_atomically(approved_path, stream.read())
    for path in pruned:
        os.remove(path)
        warnings.warn(f"{path}: removed, as it has no new picture (--prune)", UserWarning,
                      stacklevel=3)


def _data_uri(picture: np.ndarray | None) -> str:
    from wgshade.formats.images import encode_image

    if picture is None:
        return ""
    return "data:image/png;base64," + base64.b64encode(
        encode_image(_shown(picture), ".png")).decode()


def report_html(failures: Sequence[Failure], checked: int | None = None,
                tolerance: Tolerance | None = None, approved: bool = False) -> str:
    """One self-contained page: each failure's approved, new and difference pictures."""
    rows = []
    for failure in failures:
        cells = []
        for title, picture in (("approved", failure.approved), ("new", failure.new),
                               (f"difference x{DIFFERENCE_SCALE}",
                                difference_picture(failure.approved, failure.new)
                                if failure.approved is not None and failure.new is not None
                                else None)):
            body = f'<img src="{_data_uri(picture)}" alt="{title}">' if picture is not None \
                else "<p>(none)</p>"
            cells.append(f"<figure>{body}<figcaption>{title}</figcaption></figure>")
        rows.append(f"<section><h2>{html.escape(failure.comparison.name)}</h2>"
                    f"<p>{html.escape(failure.comparison.reason)}</p>"
                    f"<div class=row>{''.join(cells)}</div></section>")
    summary = f"{len(failures)}" + (f" of {checked}" if checked is not None else "") + \
        " pictures failed"
    if tolerance is not None:
        summary += html.escape(
            f" (max difference {tolerance.max_diff} levels, at most "
            f"{tolerance.max_fraction:.3%} of pixels beyond it"
            + (f", SSIM at least {tolerance.min_ssim}" if tolerance.min_ssim is not None
               else "") + ")")
    if approved and failures:
        summary += "; the new pictures are now approved"
    return ("<!doctype html><meta charset=utf-8><title>wgshade check</title><style>"
            "body{font-family:sans-serif;background:#222;color:#eee}"
            ".row{display:flex;gap:1em;flex-wrap:wrap}img{image-rendering:pixelated;"
            "max-width:32em;background:#000}figure{margin:0}</style>"
            f"<h1>wgshade check</h1><p>{summary}</p>{''.join(rows)}")


def write_report(path: str, failures: Sequence[Failure], checked: int | None = None,
                 tolerance: Tolerance | None = None, approved: bool = False) -> None:
    from wgshade.formats.images import write_bytes_atomically

    write_bytes_atomically(path, report_html(failures, checked, tolerance, approved).encode())
