"""The benchmark suite: every mode, size, mesh and light count, with the floors measured in
the same run, start-up times, load times and peak memory.

    .venv/bin/python benchmarks/suite.py [--json bench-results/suite.json] [--quick]

Frame = render, output pass and readback into numpy (steady state, median). Every frame is also
given as a ratio to the raw wgpu-py Blinn-Phong floor (floor.py: straight-line code) of the
same mesh, size and number of lights, timed in turn with it round after round (the median of
the rounds' ratios); the floors of 1, 8 and 64 lights as ratios to the 2-light one.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from floor import interleaved_ms  # noqa: E402
from frame import bench_scene, cold_start_seconds, floor_for  # noqa: E402

from wgshade.geometry.primitives import icosphere
from wgshade.renderer import Renderer  # noqa: E402

MODES = ("phong", "flat", "gouraud", "wireframe")


def timed_command(arguments: list[str], repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(arguments, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def peak_memory_gib(size: int) -> float:
    """Peak resident memory of a process that renders one size x size phong picture."""
    code = ("import resource, sys; sys.path.insert(0, 'benchmarks');"
            "from frame import bench_scene; from wgshade.renderer import Renderer;"
            f"Renderer().render(bench_scene({size}), mode='phong');"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    output = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                            text=True).stdout
    return int(output.split()[-1]) / 2**20


def load_seconds(path: str) -> float:
    """A PLY without normals: load, averaged normals, upload (process already warm)."""
    from wgshade.formats.meshes import load_mesh_file
    from wgshade.scene.objects import Object, Scene

    renderer = Renderer()
    start = time.perf_counter()
    mesh = load_mesh_file(path)
    geometry = renderer.geometry(Scene(objects=[Object(mesh)]))
    geometry.normals(renderer.context)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--json")
    parser.add_argument("--quick", action="store_true", help="82k triangles only, fewer repeats")
    args = parser.parse_args()
    renderer = Renderer()
    results: dict[str, float] = {}
    rows: list[tuple[str, float, str]] = []

    subdivisions = (6,) if args.quick else (6, 8)
    for level in subdivisions:
        mesh = icosphere(level)
        triangles = len(mesh.faces)
        repeats = (5 if args.quick else 9) if level == 6 else 5
        for size in (512, 1024):
            floor = floor_for(renderer.device.device, bench_scene(size, mesh=mesh))
            tag = f"{triangles // 1000}k {size}"
            frames = {"floor": floor.blinn_frame, "full-screen": floor.fullscreen_frame}
            for lights in (1, 2, 8, 64):
                scene = bench_scene(size, lights, mesh=mesh)
                if lights != 2:   # each frame against the floor of as many lights
                    frames[f"floor {lights} lights"] = floor_for(renderer.device.device,
                                                                 scene).blinn_frame
                for mode in MODES:
                    if lights not in (2, 8) and mode != "phong" and not args.quick:
                        if not (lights == 1 and mode == "gouraud"):
                            continue
                    frames[f"{mode} {tag} {lights} lights"] = (
                        lambda scene=scene, mode=mode: renderer.render(scene, mode=mode))
            # Round after round, the floor and every frame in turn: each ratio is the median
            # of the rounds' ratios, which this machine's drifts touch least.
            times = interleaved_ms(frames, repeats)
            raw = float(np.median(times["floor"]))
            results[f"floor blinn {tag}"] = raw
            rows.append((f"floor: raw Blinn-Phong, {tag}", raw, "1.00"))
            for key in list(frames)[1:]:
                ms = float(np.median(times[key]))
                lights = key.split()[-2] if key.endswith(" lights") else "2"
                base = "floor" if lights == "2" or key.startswith("floor") else \
                    f"floor {lights} lights"
                ratio = float(np.median(times[key] / times[base]))
                results[f"floor fullscreen {size}" if key == "full-screen" else key] = ms
                label = f"floor: full-screen triangle, {size}" if key == "full-screen" else key
                rows.append((label, ms, f"{ratio:.2f}"))
    for size in (512, 1024):
        one = results[f"phong 81k {size} 1 lights"]
        eight = results[f"phong 81k {size} 8 lights"]
        results[f"cost per light phong 81k {size}"] = (eight - one) / 7
        rows.append((f"phong 81k {size}: 8 lights / 1 light", eight / one, "ratio"))
        rows.append((f"phong 81k {size}: cost per extra light", (eight - one) / 7, "ms"))

    from wgshade.figures.tools import orbit

    base = bench_scene(512)
    scenes = orbit(base, 120, "light")
    renderer.render(scenes[0])
    # Three runs of each, in turn with the floor's 120 frames of the same scene: medians.
    floor = floor_for(renderer.device.device, base)
    floor.blinn_frame()
    rates: dict[str, list[float]] = {"wgshade": [], "floor": []}
    for _ in range(3):
        start = time.perf_counter()
        for _ in renderer.frames(scenes):
            pass
        rates["wgshade"].append(120 / (time.perf_counter() - start))
        start = time.perf_counter()
        for _ in range(120):
            floor.blinn_frame()
        rates["floor"].append(120 / (time.perf_counter() - start))
    fps, floor_fps = (float(np.median(rates[name])) for name in ("wgshade", "floor"))
    results["animation 120 frames 512 fps"] = fps
    results["animation floor 120 frames 512 fps"] = floor_fps
    rows.append(("animation: floor, 120 raw Blinn-Phong frames 512", floor_fps, "fps"))
    rows.append(("animation: 120 frames 512 phong, moving light", fps, f"{floor_fps / fps:.2f}"))

    folder = tempfile.mkdtemp()
    ray = os.path.join(os.path.dirname(__file__), "..", "scenes", "four_modes.ray")
    cold = timed_command([sys.executable, "-m", "wgshade", "render", ray, "-o",
                          os.path.join(folder, "cold.png")])
    cold_mesh, raw_cold = cold_start_seconds()
    helptime = timed_command([sys.executable, "-m", "wgshade", "--help"], 5)
    results["cold render .ray s"] = cold
    results["cold render 82k PLY 1024 s"] = cold_mesh
    results["cold raw floor 82k PLY 1024 s"] = raw_cold
    results["help s"] = helptime
    rows.append(("cold: raw wgpu-py floor script, 82k PLY 1024", raw_cold, "s"))
    rows.append(("cold: wgshade render, 82k PLY 1024", cold_mesh, f"{cold_mesh / raw_cold:.2f}"))
    rows.append(("cold: wgshade render scenes/four_modes.ray", cold, f"{cold / raw_cold:.2f}"))
    rows.append(("cold: wgshade --help", helptime, "s"))

    if not args.quick:
        import trimesh

        ply = os.path.join(folder, "big.ply")
        trimesh.creation.icosphere(subdivisions=8).export(ply)
        seconds = load_seconds(ply)
        results["load normals upload 1.3M s"] = seconds
        rows.append(("1.3M triangles: load PLY, normals, upload", seconds, "s"))
        memory = peak_memory_gib(4096)
        results["peak memory 4096 GiB"] = memory
        rows.append(("peak memory, 4096x4096 phong", memory, "GiB"))
    results["this process peak GiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20

    print(f"{'what':52s} {'value':>10s} {'x floor':>8s}")
    for name, value, unit in rows:
        print(f"{name:52s} {value:10.2f} {unit:>8s}")
    if args.json:
        os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
        with open(args.json, "w") as stream:
            json.dump(results, stream, indent=2)


if __name__ == "__main__":
    main()
