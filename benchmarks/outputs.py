"""What outputs beyond colour cost: a 1024x1024 frame of the benchmark sphere with and without
depth, ids, normals and positions, in Phong (ids carried in the deferred surface) and Gouraud
(ids in a second target, by the primitive's index), measured in the same run.

    .venv/bin/python benchmarks/outputs.py [--repeats N] [--size S]

Frames are timed in turn, round after round; prints each median and the median of each
round's ratio to the colour-only frame of the same mode (the issue's target: depth and ids
add at most 15% to a Phong frame).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from floor import interleaved_ms  # noqa: E402
from frame import bench_scene  # noqa: E402

from wgshade.renderer import Renderer  # noqa: E402

CASES: dict[str, tuple[str, ...] | None] = {
    "colour": None,
    "colour + depth": ("colour", "depth"),
    "colour + depth + ids": ("colour", "depth", "object", "face"),
    "colour + all": ("colour", "depth", "normal", "object", "face", "position"),
    "depth + ids alone": ("depth", "object", "face"),
}
MODES = ("phong", "gouraud")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--size", type=int, default=1024)
    args = parser.parse_args()
    renderer = Renderer()
    scene = bench_scene(args.size)
    times = interleaved_ms({
        f"{mode}: {name}": (lambda outputs=outputs, mode=mode: renderer.render(
            scene, outputs=outputs, mode=mode))
        for mode in MODES for name, outputs in CASES.items()}, args.repeats)
    print(f"{args.size}x{args.size}, 82k triangles, median of {args.repeats} rounds")
    print(f"{'mode':8s} {'outputs':28s} {'median ms':>10s} {'x colour':>9s}")
    for mode in MODES:
        for name in CASES:
            case = times[f"{mode}: {name}"]
            ratio = float(np.median(case / times[f"{mode}: colour"]))
            print(f"{mode:8s} {name:28s} {float(np.median(case)):10.2f} {ratio:9.3f}")


if __name__ == "__main__":
    main()
