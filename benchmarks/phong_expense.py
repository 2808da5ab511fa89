"""The notes' "reducing the expense of Phong shading": the same 1024x1024 Phong frame of the
benchmark sphere under 8 lights at infinity, Blinn's (N.H)^n with the viewer at infinity,
with the exact power, the notes' rational stand-in (Schlick's) and the look-up table, and H
computed per pixel or once a frame (CONSTANT_HALFWAY), frames timed in turn, round after round.

    .venv/bin/python benchmarks/phong_expense.py [--size 1024] [--repeats 15]

Prints each variant's median frame and the median of the rounds' ratios to the first.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from floor import interleaved_ms  # noqa: E402
from frame import bench_scene  # noqa: E402

from wgshade.gpu import shaders  # noqa: E402
from wgshade.renderer import Renderer  # noqa: E402
from wgshade.scene.lights import Light


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    scene = bench_scene(args.size, lights=1)
    angles = np.linspace(0.0, 2.0 * np.pi, 8, endpoint=False)
    scene = replace(scene, lights=[Light.directional((np.cos(a), -1.0, np.sin(a)),
                                                     (0.12, 0.12, 0.12)) for a in angles])
    with_constant = Renderer()
    per_pixel = Renderer(device=with_constant.device)
    constants = shaders.Model.constants

    def without_constant_halfway(model: shaders.Model) -> dict[str, float]:
        return {**constants(model), "CONSTANT_HALFWAY": 0}

    def per_pixel_frame(power: str) -> None:
        shaders.Model.constants = without_constant_halfway   # type: ignore[method-assign]
        try:
            per_pixel.render(scene, mode="phong", specular="blinn", viewer="infinite",
                             power=power)
        finally:
            shaders.Model.constants = constants   # type: ignore[method-assign]

    powers = ("exact", "approx", "table")
    # pipelines are built (and their constants read) on first use: one of each, first
    for power in powers:
        per_pixel_frame(power)
    frames = {f"{power}, H per pixel": (lambda power=power: per_pixel_frame(power))
              for power in powers}
    frames.update({f"{power}, H once a frame": (lambda power=power: with_constant.render(
        scene, mode="phong", specular="blinn", viewer="infinite", power=power))
        for power in powers})
    times = interleaved_ms(frames, args.repeats)
    base = times["exact, H per pixel"]
    print(f"{args.size}x{args.size}, 8 lights at infinity, Blinn, viewer at infinity")
    for name, values in times.items():
        print(f"{name:24s} {np.median(values):7.2f} ms  {np.median(values / base):5.2f}x")


if __name__ == "__main__":
    main()
