"""Frame time against the share of the picture the object covers: the benchmark sphere seen
from farther or nearer so that it covers about 5%, 25%, 50% and 100% of the picture, each
mode beside the straight-line floor of the same view, timed in turn.

    .venv/bin/python benchmarks/coverage.py [--repeats N] [--size S]

Prints each median, the median of each round's ratio to the floor, and the coverage measured
from the depth output.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from floor import interleaved_ms  # noqa: E402
from frame import bench_scene, floor_for  # noqa: E402

from wgshade.geometry.primitives import icosphere
from wgshade.renderer import Renderer  # noqa: E402

FOV = 40.0
MODES = ("phong", "gouraud", "flat")


def distance_for(coverage: float) -> float:
    """The eye's distance from the unit sphere at which its disc covers `coverage` of a square
    picture (a disc wider than the picture's diagonal for 1)."""
    radius = math.sqrt(4.0 * coverage / math.pi) if coverage < 1.0 else 1.5
    return 1.0 / math.sin(math.atan(radius * math.tan(math.radians(FOV / 2.0))))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--size", type=int, default=1024)
    args = parser.parse_args()
    renderer = Renderer()
    mesh = icosphere(6)
    print(f"{args.size}x{args.size}, 82k triangles, median of {args.repeats} rounds")
    print(f"{'coverage':>9s} {'measured':>9s} {'what':10s} {'median ms':>10s} {'x floor':>8s}")
    for coverage in (0.05, 0.25, 0.5, 1.0):
        scene = bench_scene(args.size, mesh=mesh)
        scene = replace(scene, camera=replace(scene.camera, eye=(0.0, -distance_for(coverage),
                                                                 0.0)))
        measured = float(np.isfinite(renderer.render(scene, outputs=("depth",))["depth"]).mean())
        floor = floor_for(renderer.device.device, scene)
        times = interleaved_ms({"floor": floor.blinn_frame, **{
            mode: (lambda mode=mode: renderer.render(scene, mode=mode)) for mode in MODES}},
            args.repeats)
        for name, values in times.items():
            ratio = float(np.median(values / times["floor"]))
            print(f"{coverage:9.0%} {measured:9.1%} {name:10s} {float(np.median(values)):10.2f} "
                  f"{ratio:8.2f}")


if __name__ == "__main__":
    main()
