"""The notes' figures as tools: comparison sheets, animations, scan-line profiles, power curves.

Plots need matplotlib (`pip install wgshade[plots]`), imported only by the functions that plot.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from wgshade.figures.sheets import labelled_row
from wgshade.figures.titles import MODE_TITLES, NORMALISE_TITLES
from wgshade.formats.images import check_output_path, write_bytes_atomically
from wgshade.renderer import Renderer
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.objects import Scene
from wgshade.scene.options import RASTER_MODES

VARIATIONS: dict[str, list[tuple[str, dict[str, Any]]]] = {
    "specular": [("Phong (R.V)^n", {"specular": "phong"}),
                 ("Blinn (N.H)^n", {"specular": "blinn"})],
    "power": [("exact cos^n", {"power": "exact"}),
              ("cos / (n - n cos + cos)", {"power": "approx"}),
              ("cos^n from a table", {"power": "table"})],
    "normalise": [(title, {"normalise": mode}) for mode, title in NORMALISE_TITLES.items()],
    "interpolation": [("perspective-correct", {"interpolation": "perspective"}),
                      ("screen space", {"interpolation": "screen"}),
                      ("scan line", {"interpolation": "scanline"})],
}


def variants(vary: str | None = None,
             modes: Sequence[str] | None = None) -> list[tuple[str, dict[str, Any]]]:
    """(title, render options) for each panel: one per shading mode, or one per value of
    `vary` (in the scene's own mode, or in each of `modes`)."""
    if vary is None:
        return [(MODE_TITLES[mode], {"mode": mode}) for mode in (modes or RASTER_MODES)]
    if vary not in VARIATIONS:
        raise InputError(f"unknown variation {vary!r}; choose one of {', '.join(VARIATIONS)}")
    if not modes:
        return VARIATIONS[vary]
    return [(f"{MODE_TITLES[mode]}: {title}", {**options, "mode": mode})
            for mode in modes for title, options in VARIATIONS[vary]]


def compare(scene: Scene, panels: Sequence[tuple[str, dict[str, Any]]],
            renderer: Renderer | None = None) -> np.ndarray:
    """A labelled contact sheet: the scene rendered once per panel, side by side."""
    renderer = renderer or Renderer()
    images = [renderer.render(scene, **options) for _, options in panels]
    return labelled_row(images, [title for title, _ in panels])


def _rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    cross = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]],
                      [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


def orbit(scene: Scene, frames: int, what: str) -> list[Scene]:
    """`frames` copies of the scene with the first light (what="light") or the eye
    (what="eye") carried once round the look point, about the camera's up vector."""
    if frames < 1:
        raise InputError(f"an animation needs at least 1 frame, got {frames}")
    if what not in ("light", "eye"):
        raise InputError(f"orbit the light or the eye, not {what!r}")
    if what == "light" and not scene.lights:
        raise InputError("the scene has no light to move")
    camera = scene.camera
    centre = np.asarray(camera.look, dtype=np.float64)
    scenes = []
    for step in range(frames):
        turn = _rotation_about(np.asarray(camera.up, dtype=np.float64),
                               2.0 * math.pi * step / frames)
        if what == "eye":
            eye = centre + turn @ (np.asarray(camera.eye) - centre)
            scenes.append(replace(scene, camera=replace(camera, eye=tuple(eye))))
            continue
        light = scene.lights[0]
        if light.position is not None:
            moved = replace(light, position=tuple(centre + turn @ (np.asarray(light.position)
                                                                   - centre)))
        else:
            assert light.direction is not None
            moved = Light(colour=light.colour, direction=tuple(turn @ np.asarray(light.direction)))
        scenes.append(replace(scene, lights=[moved, *scene.lights[1:]]))
    return scenes


ANIMATION_EXTENSIONS = (".gif", ".mp4")


def check_animation_path(path: str) -> None:
    check_output_path(path, ANIMATION_EXTENSIONS)
    if path.lower().endswith(".mp4"):
        try:
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise InputError("writing MP4 needs imageio's ffmpeg plugin: "
                             "pip install 'wgshade[video]' (or use .gif)") from None


def write_animation(path: str, frames: Iterable[np.ndarray], fps: float = 12.0) -> int:
    """Encode frames to GIF or MP4, atomically; returns the number of frames."""
    check_animation_path(path)
    if not (math.isfinite(fps) and fps > 0):
        raise InputError(f"fps must be > 0, got {fps}")
    extension = os.path.splitext(path)[1].lower()
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".wgshade-", suffix=extension, dir=folder)
    os.close(handle)
    count = 0
    try:
        if extension == ".gif":
            stack = [frame for frame in frames]
            count = len(stack)
            write_gif(temporary, stack, fps)
        else:
            import imageio.v2 as iio2

            with iio2.get_writer(temporary, format="FFMPEG", fps=fps, macro_block_size=1) as writer:
                for frame in frames:
                    writer.append_data(frame[..., :3])
                    count += 1
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    finally:
        if os.path.exists(temporary):
            os.unlink(temporary)
    return count


GIF_PALETTE_SAMPLES = 1 << 20  # pixels the shared palette is chosen from


def write_gif(path: str, frames: list[np.ndarray], fps: float) -> None:
    """A looping GIF whose frames share one 256-colour palette, chosen by median cut from
    all of them: a colour that stays put maps to the same entry in every frame (no flicker),
    and smooth shading keeps up to 256 levels. No dithering: it would add noise to the very
    bands a Mach-band lesson looks at."""
    from PIL import Image

    pixels = np.concatenate([frame[..., :3].reshape(-1, 3) for frame in frames])
    step = max(1, len(pixels) // GIF_PALETTE_SAMPLES)
    sample = Image.fromarray(np.ascontiguousarray(pixels[::step]).reshape(-1, 1, 3))
    palette = sample.quantize(256, method=Image.Quantize.MEDIANCUT)
    indexed = [Image.fromarray(np.ascontiguousarray(frame[..., :3])).quantize(
        palette=palette, dither=Image.Dither.NONE) for frame in frames]
    indexed[0].save(path, format="GIF", save_all=True, append_images=indexed[1:],
                    duration=1000.0 / fps, loop=0, optimize=False)


def with_progress(items: Iterator[np.ndarray], total: int, label: str,
                  quiet: bool = False) -> Iterator[np.ndarray]:
    """A progress bar on the terminal (stderr), silent when it is not a TTY or when quiet."""
    import sys

    if quiet or not sys.stderr.isatty():
        yield from items
        return
    from tqdm import tqdm

    yield from tqdm(items, total=total, desc=label, unit="frame", file=sys.stderr)


def profile(scene: Scene, row: int, modes: Sequence[str],
            renderer: Renderer | None = None) -> dict[str, np.ndarray]:
    """Each mode's pixels (W, 3) along image row `row` (0 is the top)."""
    if not 0 <= row < scene.camera.height:
        raise InputError(f"row {row} is outside the picture (0..{scene.camera.height - 1})")
    renderer = renderer or Renderer()
    return {mode: renderer.render(scene, mode=mode)[row, :, :3] for mode in modes}


def profile_csv(profiles: dict[str, np.ndarray]) -> str:
    """x, then each mode's r g b and intensity (the mean of the channels), one row a pixel."""
    header = ["x"] + [f"{mode}_{part}" for mode in profiles
                      for part in ("r", "g", "b", "intensity")]
    width = len(next(iter(profiles.values())))
    lines = [",".join(header)]
    for x in range(width):
        cells = [str(x)]
        for values in profiles.values():
            r, g, b = (int(v) for v in values[x])
            cells += [str(r), str(g), str(b), f"{(r + g + b) / 3.0:.3f}"]
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def pyplot() -> Any:
    try:
        import matplotlib
    except ImportError:
        raise InputError("plots need matplotlib: pip install 'wgshade[plots]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(figure: Any, path: str) -> None:
    import io

    check_output_path(path, (".png", ".svg", ".pdf"))
    buffer = io.BytesIO()
    figure.savefig(buffer, format=os.path.splitext(path)[1][1:].lower(), dpi=100)
    write_bytes_atomically(path, buffer.getvalue())


def plot_profile(profiles: dict[str, np.ndarray], row: int, path: str) -> None:
    """The notes' Mach-band figure: intensity along one scan line, one curve a mode."""
    plt = pyplot()
    figure, axes = plt.subplots(figsize=(8, 4))
    for mode, values in profiles.items():
        axes.plot(values.mean(axis=1), label=MODE_TITLES.get(mode, mode), linewidth=1.2)
    axes.set_xlabel("distance along the scan line (pixels)")
    axes.set_ylabel("intensity (0-255, mean of r g b)")
    axes.set_title(f"Scan line {row}")
    axes.legend()
    figure.tight_layout()
    save_figure(figure, path)
    plt.close(figure)


def plot_curves(path: str, powers: Sequence[float] = (1, 2, 8, 64)) -> None:
    """The notes' specular-power figure: cos(t)^n beside cos/(n - n cos + cos)."""
    from wgshade.model.illumination import cos_power

    plt = pyplot()
    angles = np.linspace(0.0, math.pi / 2.0, 400)
    cosine = np.cos(angles)
    figure, all_axes = plt.subplots(1, len(powers), figsize=(3.2 * len(powers), 3.2),
                                    sharey=True)
    for axes, n in zip(np.atleast_1d(all_axes), powers):
        axes.plot(np.degrees(angles), cos_power(cosine, n, "exact"), label="cos(t)^n")
        axes.plot(np.degrees(angles), cos_power(cosine, n, "approx"), "--",
                  label="cos/(n - n cos + cos)")
        axes.set_title(f"n = {n:g}")
        axes.set_xlabel("angle t (degrees)")
    np.atleast_1d(all_axes)[0].legend(fontsize=8)
    figure.tight_layout()
    save_figure(figure, path)
    plt.close(figure)


def plot_fresnel(path: str) -> None:
    """Fr (and Ft = 1 - Fr) against the angle of incidence for glass and a metal, the exact
    equation beside Schlick's."""
    from wgshade.model.illumination import fresnel

    plt = pyplot()
    angles = np.linspace(0.0, 90.0, 361)
    cosine = np.cos(np.radians(angles))
    figure, (glass_axes, metal_axes) = plt.subplots(1, 2, figsize=(9, 3.4), sharey=True)
    glass = fresnel(cosine, (1.5,) * 3, (0.0,) * 3)[:, 0]
    glass_axes.plot(angles, glass, label="Fr, exact")
    glass_axes.plot(angles, fresnel(cosine, (1.5,) * 3, (0.0,) * 3, "schlick")[:, 0], "--",
                    label="Fr, Schlick")
    glass_axes.plot(angles, 1.0 - glass, label="Ft = 1 - Fr")
    glass_axes.set_title("glass, n = 1.5")
    metal = fresnel(cosine, (0.44, 0.53, 1.1), (3.7, 2.8, 1.8))
    schlick = fresnel(cosine, (0.44, 0.53, 1.1), (3.7, 2.8, 1.8), "schlick")
    for channel, colour in enumerate(("tab:red", "tab:green", "tab:blue")):
        metal_axes.plot(angles, metal[:, channel], color=colour)
        metal_axes.plot(angles, schlick[:, channel], "--", color=colour)
    metal_axes.set_title("metal, n + ik per channel (dashed: Schlick)")
    for axes in (glass_axes, metal_axes):
        axes.set_xlabel("angle of incidence (degrees)")
    glass_axes.set_ylabel("share of the light")
    glass_axes.legend(fontsize=8)
    figure.tight_layout()
    save_figure(figure, path)
    plt.close(figure)


def plot_albedo(path: str, roughnesses: Sequence[float] = (0.1, 0.3, 0.6, 1.0),
                device: object = None) -> None:
    """The physical model's directional albedo against the view angle, per roughness, for
    a white plastic and a metal (integrated on the device)."""
    from wgshade.model.physical import directional_albedo
    from wgshade.scene.materials import Material

    plt = pyplot()
    angles = np.arange(0.0, 88.0, 2.0)
    surfaces = {"white plastic (n = 1.5)": Material(diffuse=(1.0, 1.0, 1.0), index=1.5),
                "metal (red channel)": Material(conductor=((0.44, 0.53, 1.1),
                                                           (3.7, 2.8, 1.8)))}
    figure, all_axes = plt.subplots(1, 2, figsize=(9, 3.4), sharey=True)
    for axes, (title, material) in zip(all_axes, surfaces.items()):
        albedo = directional_albedo(material, angles, roughnesses, device=device)
        for row, roughness in enumerate(roughnesses):
            axes.plot(angles, albedo[row, :, 0], label=f"roughness {roughness:g}")
        axes.axhline(1.0, color="grey", linewidth=0.8)
        axes.set_title(title)
        axes.set_xlabel("view angle from the normal (degrees)")
    all_axes[0].set_ylabel("directional albedo")
    all_axes[0].set_ylim(0.0, 1.05)
    all_axes[0].legend(fontsize=8)
    figure.tight_layout()
    save_figure(figure, path)
    plt.close(figure)


def plot_energy(path: str, distances: Sequence[float] = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0),
                renderer: Renderer | None = None) -> None:
    """The notes' first slide: a point source's intensity (per solid angle) is the same at
    every distance, while the energy reaching a surface falls as 1/d^2. The dots are rendered:
    the centre pixel of a white quad facing a point light of inverse-square attenuation."""
    from wgshade.scene.camera import Camera
    from wgshade.scene.lights import Light
    from wgshade.scene.materials import Material
    from wgshade.scene.objects import Mesh, Object, Scene

    quad = Mesh(np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0],
                          [-1.0, 1.0, 0.0]]), np.array([[0, 1, 2], [0, 2, 3]]))
    white = Material(ambient=(0.0, 0.0, 0.0), diffuse=(1.0, 1.0, 1.0), specular=(0, 0, 0))
    renderer = renderer or Renderer()
    measured = []
    for distance in distances:
        scene = Scene([Object(quad, white)], [Light.point((0.0, 0.0, distance),
                                                          attenuation="inverse-square")],
                      Camera(eye=(0.0, -0.01, 6.0), look=(0.0, 0.0, 0.0), fov=30.0,
                             width=33, height=33))
        measured.append(renderer.render(scene)[16, 16, 0] / 255.0)
    plt = pyplot()
    figure, axes = plt.subplots(figsize=(6, 3.4))
    curve = np.linspace(min(distances), max(distances), 200)
    axes.plot(curve, np.ones_like(curve), label="intensity I (per steradian): constant")
    axes.plot(curve, 1.0 / curve ** 2, label="energy E = I / d^2 on a facing surface")
    axes.plot(distances, measured, "o", label="rendered (inverse-square fatt)")
    axes.set_xlabel("distance d from the point source")
    axes.set_ylabel("relative to d = 1")
    axes.legend(fontsize=8)
    figure.tight_layout()
    save_figure(figure, path)
    plt.close(figure)
