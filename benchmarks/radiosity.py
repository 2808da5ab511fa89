"""Radiosity on the Cornell box: the solve (elements, patches, shots, seconds), then frames
after it against the same frames without radiosity, timed in turn, round after round.

    PYTHONPATH=. .venv/bin/python benchmarks/radiosity.py [--patch-size 120] [--residual 0.001]
                                             [--elements N] [--size 512] [--repeats 9]

(`--elements 4`: every patch cut 4 x 4, about 10,000 elements at 120 mm.)
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from dataclasses import replace

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from floor import interleaved_ms  # noqa: E402

from wgshade.formats.rayfile import load_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.renderer import Renderer  # noqa: E402
from wgshade.scene.lights import Light

CORNELL = os.path.join(os.path.dirname(__file__), "..", "scenes", "cornell_box.ray")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--patch-size", type=float, default=120.0)
    parser.add_argument("--residual", type=float, default=1e-3)
    parser.add_argument("--elements", type=int, default=None)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        scene = load_scene(CORNELL)
    scene = replace(scene, camera=scene.camera.with_size(args.size, args.size),
                    options=replace(scene.options, patch_size=args.patch_size,
                                    residual=args.residual, elements=args.elements))
    renderer = Renderer()
    started = time.perf_counter()
    solution = renderer.radiosity(scene)
    seconds = time.perf_counter() - started
    elements = solution.elements
    print(f"Cornell box, patch size {args.patch_size:g}: {len(elements.patch_corners)} patches "
          f"({np.sum(elements.levels > elements.levels.min())} cut finer), "
          f"{len(elements.areas)} elements; {solution.shots} shots to unshot "
          f"{solution.residual:.3%} in {seconds:.2f} s ({solution.shots / seconds:.0f} shots/s)")
    # the same room lit by a point light where the lamp is, without radiosity: its own
    # triangles, and the display's (the elements)
    lit = replace(scene, lights=[Light.point((278.0, 540.0, 279.5), (0.87, 0.74, 0.565))])
    cut = replace(lit, objects=[replace(obj, mesh=mesh) for obj, mesh in
                                zip(lit.objects, elements.meshes)])
    frames = {}
    for mode in ("flat", "gouraud", "phong"):
        frames[f"{mode}, radiosity"] = lambda mode=mode: renderer.render(scene, mode=mode)
        frames[f"{mode}, without"] = lambda mode=mode: renderer.render(lit, mode=mode,
                                                                       radiosity=False)
        frames[f"{mode}, cut"] = lambda mode=mode: renderer.render(cut, mode=mode,
                                                                   radiosity=False)
    times = interleaved_ms(frames, args.repeats)
    triangles = sum(len(obj.mesh.faces) for obj in scene.objects)
    print(f"{args.size}x{args.size} frames after the solve, median of {args.repeats} rounds; "
          f"without radiosity: the room's {triangles} triangles, and the display's "
          f"{sum(len(mesh.faces) for mesh in elements.meshes)}")
    for mode in ("flat", "gouraud", "phong"):
        with_radiosity = times[f"{mode}, radiosity"]
        without, cut_ms = times[f"{mode}, without"], times[f"{mode}, cut"]
        print(f"{mode:8s} radiosity {np.median(with_radiosity):7.2f} ms   without "
              f"{np.median(without):7.2f} ms (ratio {np.median(with_radiosity / without):5.2f})"
              f"   display's triangles without {np.median(cut_ms):7.2f} ms "
              f"(ratio {np.median(with_radiosity / cut_ms):5.2f})")


if __name__ == "__main__":
    main()
