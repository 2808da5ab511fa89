"""What the output (normalisation) pass costs, against the whole frame, measured in one run.

    .venv/bin/python benchmarks/normalise.py [--size 1024] [--repeats N]

Scene: 82k-triangle sphere, phong mode, 8 lights. For each normalise mode: the median frame
(render, output passes, readback) and the median of the output passes alone, dispatched on the
frame's own targets in a submit of their own (so the figure includes a submit and a map).
Phong is lit in the output pass (deferred), so the pass's figure includes the lighting.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

sys.path.insert(0, os.path.dirname(__file__))

from floor import median_ms  # noqa: E402
from frame import bench_scene  # noqa: E402

from wgshade.gpu.passes import Tile  # noqa: E402
from wgshade.output.output_pass import OutputPass  # noqa: E402
from wgshade.plan import plan_tile  # noqa: E402
from wgshade.renderer import Renderer  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--repeats", type=int, default=20)
    args = parser.parse_args()
    renderer = Renderer()
    scene = bench_scene(args.size, lights=8)
    print(f"{'normalise':10s} {'frame ms':>9s} {'pass ms':>8s} {'share':>6s}")
    for mode in ("saturate", "clamp", "max", "frame"):
        frame_ms = median_ms(lambda: renderer.render(scene, mode="phong", normalise=mode),
                             args.repeats)
        targets = renderer._targets_for(args.size, args.size)
        options = replace(scene.options, mode="phong", normalise=mode)
        gpu = renderer.device.device
        geometry = renderer.geometry(scene)
        plan = plan_tile(scene, options, geometry, (0, 0, args.size, args.size),
                         reset_peak=False, reduce=mode == "frame", to_pixels=True)
        tile = Tile(renderer.context, scene, options, geometry, targets, plan)

        def output_passes() -> None:
            encoder = gpu.create_command_encoder()
            OutputPass().encode(encoder, tile)
            gpu.queue.submit([encoder.finish()])
            targets.readback.map_sync(renderer.context.wgpu.MapMode.READ)
            targets.readback.unmap()

        pass_ms = median_ms(output_passes, args.repeats)
        print(f"{mode:10s} {frame_ms:9.2f} {pass_ms:8.2f} {pass_ms / frame_ms:6.1%}")


if __name__ == "__main__":
    main()
