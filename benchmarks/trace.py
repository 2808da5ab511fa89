"""The trace mode's cost against the raster Phong frame of the same scene, measured in turn.

    .venv/bin/python benchmarks/trace.py [--repeats N] [--size S] [--rayshade PATH/TO/ray]

Scene (the issue's): the benchmark's 82k-triangle icosphere standing on a floor, a point light
and a light at infinity, both casting shadows, reflect 0.3 on the sphere and the floor, rays to
depth 2; and the time to build the BVH over 1.3M triangles. With --rayshade (a binary built by
../shared/tools/rayshade/build.sh), the same scene in Rayshade (its exact sphere), its time per
frame after start-up: a full-size render less a 16x16 one.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

import wgshade  # noqa: E402
from floor import interleaved_ms  # noqa: E402
from wgshade import bvh  # noqa: E402
from wgshade.geometry import icosphere  # noqa: E402
from wgshade.primitives import box  # noqa: E402
from wgshade.renderer import Renderer  # noqa: E402


def sphere_on_floor(size: int) -> wgshade.Scene:
    return wgshade.Scene(
        objects=[wgshade.Object(icosphere(6, 1.0, (0.0, 0.0, 1.0)),
                                wgshade.Material(specpow=30, reflect=0.3)),
                 wgshade.Object(box(np.array([-4.0, -4.0, -0.1]), np.array([4.0, 4.0, 0.0])),
                                wgshade.Material(reflect=0.3))],
        lights=[wgshade.Light.point((3.0, -4.0, 5.0)),
                wgshade.Light.directional((-1.0, -1.0, 0.8), (0.3, 0.3, 0.3))],
        camera=wgshade.Camera(eye=(0.0, -6.0, 3.5), look=(0.0, 0.0, 0.8), fov=45.0,
                              width=size, height=size),
        options=wgshade.RenderOptions(maxdepth=2))


RAYSHADE_SCENE = """eyep 0 -6 3.5 lookp 0 0 0.8 up 0 0 1 fov {fov} screen {size} {size}
maxdepth 2
light 1 point 3 -4 5
light 0.3 directional -1 -1 0.8
surface ball ambient .1 .1 .1 diffuse .6 .6 .6 specular .5 .5 .5 specpow 30 reflect 0.3
surface floor ambient .1 .1 .1 diffuse .6 .6 .6 specular .5 .5 .5 specpow 12 reflect 0.3
sphere ball 1 0 0 1
box floor -4 -4 -0.1 4 4 0
"""


def rayshade_seconds(binary: str, size: int) -> float:
    """Rayshade's time for the scene at size x size, less its time at 16 x 16 (start-up)."""
    folder = tempfile.mkdtemp()
    times = {}
    for side in (16, size):
        path = os.path.join(folder, f"bench{side}.ray")
        with open(path, "w") as stream:
            stream.write(RAYSHADE_SCENE.format(fov=45, size=side))
        start = time.perf_counter()
        subprocess.run([binary, "-S", "1", "-j", "-O", os.path.join(folder, "out.bmp"), path],
                       check=True, capture_output=True)
        times[side] = time.perf_counter() - start
    return times[size] - times[16]


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--rayshade", help="a Rayshade binary, to time the same scene in it")
    args = parser.parse_args()
    renderer = Renderer()
    scene = sphere_on_floor(args.size)
    times = interleaved_ms({mode: (lambda mode=mode: renderer.render(scene, mode=mode))
                            for mode in ("phong", "trace")}, args.repeats)
    ratio = float(np.median(times["trace"] / times["phong"]))
    print(f"{args.size}x{args.size}, 82k-triangle sphere on a floor, 2 shadowing lights, "
          f"median of {args.repeats} rounds")
    print(f"{'phong (raster)':24s} {float(np.median(times['phong'])):9.2f} ms")
    print(f"{'trace (depth 2)':24s} {float(np.median(times['trace'])):9.2f} ms  "
          f"{ratio:.2f}x phong")
    if args.rayshade:
        seconds = rayshade_seconds(args.rayshade, args.size)
        traced = float(np.median(times["trace"])) / 1000.0
        print(f"{'Rayshade 4.0 (exact sphere)':24s} {seconds * 1000.0:9.2f} ms  "
              f"trace takes {traced / seconds:.1f}x its time")
    big = icosphere(8)
    corners = big.vertices[big.faces].astype(np.float32)
    start = time.perf_counter()
    bvh.build(corners)
    print(f"{'BVH build, ' + str(len(corners)) + ' triangles':24s} "
          f"{time.perf_counter() - start:9.2f} s")


if __name__ == "__main__":
    main()
