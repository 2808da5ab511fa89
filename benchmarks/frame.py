"""wgshade's frame times against the raw wgpu-py floor, measured in the same run.

    .venv/bin/python benchmarks/frame.py [--repeats N] [--json OUT.json]

Scene: trimesh icosphere, subdivisions 6 (82k triangles), one point and one directional light,
ambient; render, output pass and readback into numpy included. The floor (floor.py: each
light's term straight code) and every mode are timed in turn, round after round; prints each
median and the median of each round's ratio to the floor of as many lights (phong with 8 and
64 lights against 8- and 64-light floors; the first floor's loop over lights for comparison),
and phong and gouraud with each normalisation besides `saturate`; then cold `wgshade render`
beside a raw script's cold start, and a cold render's stages.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))

from floor import Floor, interleaved_ms  # noqa: E402

import wgshade  # noqa: E402
from wgshade.geometry.primitives import icosphere
from wgshade.renderer import Renderer  # noqa: E402


def bench_scene(size: int, lights: int = 2, subdivisions: int = 6,
                mesh: wgshade.Mesh | None = None) -> wgshade.Scene:
    """The benchmark sphere: 1 light is a point light, 2 adds a directional one, more add
    dim point lights round the sphere."""
    chosen = [wgshade.Light.point((3.0, 4.0, 5.0)), wgshade.Light.directional((-1.0, 1.0, 0.5))]
    chosen += [wgshade.Light.point((np.cos(k) * 4, -4.0, np.sin(k) * 4), (0.1, 0.1, 0.1))
               for k in range(max(lights - 2, 0))]
    return wgshade.Scene(
        objects=[wgshade.Object(mesh or icosphere(subdivisions), wgshade.Material(specpow=30.0))],
        lights=chosen[:lights],
        camera=wgshade.Camera(eye=(0.0, -3.2, 0.0), look=(0.0, 0.0, 0.0), fov=40.0,
                              width=size, height=size),
    )


def floor_for(device: object, scene: wgshade.Scene, unrolled: bool = True) -> Floor:
    """The raw floor drawing the scene's one mesh from its camera with its lights, with a
    standard (not reversed) depth range: near 0.1, far 100."""
    mesh = scene.objects[0].mesh
    view_proj = scene.camera.view_projection(0.1)
    near, far = 0.1, 100.0
    view_proj[2] = (far / (far - near)) * view_proj[3] - np.array([0, 0, 0,
                                                                   far * near / (far - near)])
    lights = [((*light.position, 1.0) if light.position is not None else (*light.direction, 0.0),
               tuple(light.colour)) for light in scene.lights]
    return Floor(device, mesh.vertices, mesh.faces, mesh.normals, view_proj,
                 np.asarray(scene.camera.eye), scene.camera.width, scene.camera.height,
                 lights, unrolled)


def cold_start_seconds(repeats: int = 3) -> tuple[float, float]:
    """Process start to PNG on disk, 82k-triangle mesh file at 1024x1024: `wgshade render`,
    and the raw wgpu-py floor script (benchmarks/raw_cold.py), run in turn, wgshade's modules
    compiled to bytecode first, as an installed package has them (pip compiles them; this
    sandbox sets PYTHONDONTWRITEBYTECODE, so imports would compile them again every run)."""
    import compileall

    import trimesh

    compileall.compile_dir(os.path.join(os.path.dirname(__file__), "..", "wgshade"), quiet=1)

    folder = tempfile.mkdtemp()
    mesh = os.path.join(folder, "sphere.ply")
    trimesh.creation.icosphere(subdivisions=6).export(mesh)
    output = os.path.join(folder, "out.png")
    commands = {
        "wgshade": [sys.executable, "-m", "wgshade", "render", mesh, "-o", output,
                    "--size", "1024x1024"],
        "raw": [sys.executable, os.path.join(os.path.dirname(__file__), "raw_cold.py"), mesh,
                output, "1024"],
    }
    times: dict[str, list[float]] = {name: [] for name in commands}
    for _ in range(repeats):
        for name, command in commands.items():
            start = time.perf_counter()
            subprocess.run(command, check=True, capture_output=True)
            times[name].append(time.perf_counter() - start)
    return float(np.median(times["wgshade"])), float(np.median(times["raw"]))


# The stages of a cold `wgshade render MESH -o PNG --size 1024x1024`, timed in a fresh
# process of their own as the command runs them; the process's start and the interpreter's
# own imports are what its wall time leaves over.
COLD_STAGES = """
import json, sys, time
stages, start = {}, time.perf_counter()
def lap(name):
    global start
    now = time.perf_counter()
    stages[name] = now - start
    start = now
import wgshade
from wgshade.geometry.framing import frame
from wgshade.formats.meshes import load_mesh_objects
from wgshade.formats.images import write_image
from wgshade.renderer import Renderer
lap("import wgshade")
renderer = Renderer()
lap("device (wgpu's backend, adapter, device)")
scene = frame(load_mesh_objects(sys.argv[1]), 1024, 1024)
lap("mesh file read, normals")
image = renderer.render(scene)
lap("first frame (pipelines, upload, frame)")
renderer.render(scene)
lap("second frame")
write_image(sys.argv[2], image)
lap("PNG written")
print(json.dumps(stages))
"""


def cold_stages() -> dict[str, float]:
    """Seconds of each stage of a cold render (COLD_STAGES), and of the process around them."""
    import trimesh

    folder = tempfile.mkdtemp()
    mesh = os.path.join(folder, "sphere.ply")
    trimesh.creation.icosphere(subdivisions=6).export(mesh)
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", COLD_STAGES, mesh,
                           os.path.join(folder, "out.png")],
                          check=True, capture_output=True, text=True)
    wall = time.perf_counter() - start
    stages = json.loads(done.stdout)
    stages["process start, Python"] = wall - sum(stages.values())
    return stages


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--json")
    args = parser.parse_args()
    renderer = Renderer()
    device = renderer.device.device
    results: dict[str, float] = {}
    rows = []
    mesh = icosphere(6)   # one mesh for every scene: the renderer keeps one scene's geometry
    for size in (512, 1024):
        scene = bench_scene(size, mesh=mesh)
        floor = floor_for(device, scene)
        loop = floor_for(device, scene, unrolled=False)
        modes = ("phong", "gouraud", "flat", "wireframe")
        frames = {"floor": floor.blinn_frame, "loop": loop.blinn_frame,
                  "full-screen": floor.fullscreen_frame,
                  **{mode: (lambda mode=mode: renderer.render(scene, mode=mode)) for mode in modes}}
        # a sequence's frame once its peak is known (frames() finds it in a first pass)
        peak = renderer.sequence_peak([scene], normalise="sequence")
        for normalise in ("clamp", "max", "frame", "sequence"):
            for mode in ("phong", "gouraud"):
                frames[f"{mode} {normalise}"] = (
                    lambda normalise=normalise, mode=mode: renderer.render(
                        scene, mode=mode, normalise=normalise,
                        peak=peak if normalise == "sequence" else None))
        for lights in (8, 64):
            many = bench_scene(size, lights, mesh=mesh)
            frames[f"floor {lights}"] = floor_for(device, many).blinn_frame
            frames[f"phong {lights}"] = lambda many=many: renderer.render(many, mode="phong")
        times = interleaved_ms(frames, args.repeats)
        labels = {"floor": "floor: straight-line Blinn-Phong, 2 lights",
                  "loop": "floor: the loop over 2 lights (first floor)",
                  "full-screen": "floor: full-screen triangle",
                  "floor 8": "floor: straight-line, 8 lights", "phong 8": "phong, 8 lights",
                  "floor 64": "floor: straight-line, 64 lights", "phong 64": "phong, 64 lights"}
        for name in frames:
            ms = float(np.median(times[name]))
            # against the floor of as many lights; the median of each round's ratio: robust
            # to the machine's drifts
            lights = name.split()[-1]
            base = f"floor {lights}" if name.startswith("phong ") and lights.isdigit() \
                else "floor"
            ratio = float(np.median(times[name] / times[base]))
            key = name.replace(" ", "_")
            results[f"{key}_{size}_ms"] = ms
            if name != base:
                results[f"{key}_{size}_ratio"] = ratio
            rows.append((f"{labels.get(name, name)} {size}x{size}", ms, ratio))
    results["cold_render_1024_s"], results["cold_raw_floor_1024_s"] = cold_start_seconds()
    print(f"{'what':44s} {'median ms':>10s} {'x floor':>8s}")
    for name, ms, ratio in rows:
        print(f"{name:44s} {ms:10.2f} {ratio:8.2f}")
    cold, raw_cold = results["cold_render_1024_s"], results["cold_raw_floor_1024_s"]
    print(f"{'cold: raw wgpu-py floor script 1024x1024 (s)':44s} {raw_cold:10.2f} {1.0:8.2f}")
    print(f"{'cold: wgshade render 1024x1024 (s)':44s} {cold:10.2f} {cold / raw_cold:8.2f}")
    stages = cold_stages()
    print("a cold render's stages, in a process of their own (s): " + ", ".join(
        f"{name} {seconds:.3f}" for name, seconds in stages.items()))
    results.update({f"cold_stage {name}": seconds for name, seconds in stages.items()})
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(results, stream, indent=2)


if __name__ == "__main__":
    main()
