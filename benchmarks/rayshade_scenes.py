"""The trace mode against Rayshade 4.0 on Rayshade-style scenes: each scene's warm frame in
wgshade (the Renderer and its hierarchy made, the median of rounds) against Rayshade's whole
run of the same file (start-up included, the median of rounds), and the sums over the set.

    .venv/bin/python benchmarks/rayshade_scenes.py --rayshade PATH/TO/ray [--repeats N]
                                                  [SCENE.ray ...]

By default the scenes of tests/rayshade/ that Rayshade draws as wgshade does (plane floors,
primitives, mirrors, glass, CSG, nested media, textures). Rayshade is run as the tests
compare with it: `ray -S 1 -j`, one sample a pixel, no jitter.
"""

from __future__ import annotations

import argparse
import glob
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from wgshade.formats.rayfile import load_scene  # noqa: E402
from wgshade.renderer import Renderer  # noqa: E402

FOLDER = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests",
                      "rayshade")


def rayshade_seconds(binary: str, path: str, repeats: int) -> float:
    out = os.path.join(tempfile.mkdtemp(), "out.bmp")
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([binary, "-S", "1", "-j", "-O", out, path], check=True,
                       capture_output=True, cwd=os.path.dirname(path))
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def wgshade_seconds(renderer: Renderer, path: str, repeats: int) -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = load_scene(path, mode="trace")
        renderer.render(scene, mode="trace")
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            renderer.render(scene, mode="trace")
            times.append(time.perf_counter() - start)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("scenes", nargs="*")
    parser.add_argument("--rayshade", required=True, help="a Rayshade binary (build.sh)")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    scenes = args.scenes or sorted(glob.glob(os.path.join(FOLDER, "*.ray")))
    renderer = Renderer()
    total_ours = total_theirs = 0.0
    print(f"{'scene':22s} {'wgshade warm':>13s} {'Rayshade run':>13s} {'ratio':>7s}")
    for path in scenes:
        try:
            theirs = rayshade_seconds(args.rayshade, path, args.repeats)
        except subprocess.CalledProcessError:
            print(f"{os.path.basename(path):22s} (Rayshade does not draw it: left out)")
            continue
        ours = wgshade_seconds(renderer, path, args.repeats)
        total_ours, total_theirs = total_ours + ours, total_theirs + theirs
        print(f"{os.path.basename(path):22s} {ours * 1000:10.1f} ms {theirs * 1000:10.1f} ms "
              f"{ours / theirs:6.2f}x")
    print(f"{'the set':22s} {total_ours * 1000:10.1f} ms {total_theirs * 1000:10.1f} ms "
          f"{total_ours / total_theirs:6.2f}x")


if __name__ == "__main__":
    main()
