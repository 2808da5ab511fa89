"""Rayshade's solid textures' cost in Phong at 512x512: a sphere on a plane, untextured and
with one texture on each (fbm with 4 octaves, marble, wood, checker), warm frames timed,
alternating, after a first frame of each (its pipelines built).

    .venv/bin/python benchmarks/textures.py [--repeats N] [--size 512]

Prints each texture's median seconds a frame and its ratio to the untextured frame's median
(the issue's target: at most 1.3x for noise textures of 4 octaves).
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from dataclasses import replace

import numpy as np

import wgshade
from wgshade.scene.textures import SolidTexture

SCALE = np.diag([2.0, 2.0, 2.0, 1.0])
TEXTURES = {
    "none": (),
    "fbm (4 octaves)": (SolidTexture("fbm", SCALE, (0.3, 1.0, 0.5, 2.0, 4, -0.3)),),
    "checker": (SolidTexture("checker", SCALE, surface=wgshade.Material(diffuse=(0.8, 0, 0))),),
    "marble (6)": (SolidTexture("marble", SCALE),),
    "wood (7)": (SolidTexture("wood", SCALE),),
}


def scene(textures: tuple[SolidTexture, ...], size: int) -> wgshade.Scene:
    base = wgshade.parse_scene(f"""eyep 0 -6 3 lookp 0 0 0.5 fov 45 screen {size} {size}
light 1 point 3 -2 6 noshadow
sphere 1.2 0 0 1.2
plane 0 0 0 0 0 1""")
    return replace(base, objects=[replace(obj, material=replace(obj.material, textures=textures))
                                  for obj in base.objects])


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as stream:
            for line in stream:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--only", nargs="*", default=None,
                        help="the textures to time (their names' first words), with none's")
    args = parser.parse_args()
    import warnings

    warnings.simplefilter("ignore")
    renderer = wgshade.Renderer()
    scenes = {name: scene(textures, args.size) for name, textures in TEXTURES.items()
              if args.only is None or name == "none" or name.split()[0] in args.only}
    times: dict[str, list[float]] = {name: [] for name in scenes}
    for drawn in scenes.values():
        renderer.render(drawn)
    for _ in range(args.repeats):
        for name, drawn in scenes.items():
            start = time.perf_counter()
            picture = renderer.render(drawn)
            times[name].append(time.perf_counter() - start)
            del picture
    print(f"{cpu_name()}, Phong at {args.size}x{args.size}, "
          f"median (and fastest) of {args.repeats} warm frames")
    base, fastest = statistics.median(times["none"]), min(times["none"])
    for name, seconds in times.items():
        median = statistics.median(seconds)
        print(f"  {name:16s} {median * 1000:7.1f} ms  {median / base:5.2f}x"
              f"   ({min(seconds) * 1000:5.1f} ms  {min(seconds) / fastest:5.2f}x)")


if __name__ == "__main__":
    main()
