"""The trace mode's cost against the raster Phong frame of the same scene, measured in turn.

    .venv/bin/python benchmarks/trace.py [--repeats N] [--size S] [--rayshade PATH/TO/ray]
                                         [--embree]

Scene (the issue's): the benchmark's 82k-triangle icosphere standing on a floor, a point light
and a light at infinity, both casting shadows, reflect 0.3 on the sphere and the floor, rays to
depth 2; and the time to build the BVH over 1.3M triangles. With --rayshade (a binary built by
../shared/tools/rayshade/build.sh), the same scene in Rayshade (its exact sphere), its time per
frame after start-up: a full-size render less a 16x16 one. With --embree (the `embreex`
package: pip install 'wgshade[bench]'), rays per second of Renderer.cast_rays, the trace
mode's hierarchy on the device, against Embree on the same triangles and the same rays in turn:
each pixel's primary ray (nearest hit), then a shadow ray from each hit towards the point
light (any hit), numpy arrays in and out for both.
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

from floor import interleaved_ms  # noqa: E402

import wgshade  # noqa: E402
from wgshade.geometry.primitives import box, icosphere
from wgshade.renderer import Renderer  # noqa: E402
from wgshade.trace import bvh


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


def embree_rates(renderer: Renderer, scene: wgshade.Scene, repeats: int) -> None:
    """Primary and shadow rays per second, wgshade's against Embree's, interleaved."""
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh

    corners = np.concatenate([obj.mesh.vertices[obj.mesh.faces] for obj in scene.objects])
    embree = rtcore_scene.EmbreeScene()
    TriangleMesh(embree, corners.astype(np.float32))
    origin, directions = scene.camera.pixel_rays()
    directions = directions.reshape(-1, 3)
    origins = np.broadcast_to(origin, directions.shape)
    primary = renderer.cast_rays(scene, origins, directions)
    points = origins[primary.hit] + directions[primary.hit] * primary.distance[primary.hit, None]
    towards = np.asarray(scene.lights[0].position) - points
    reach = np.linalg.norm(towards, axis=1)
    to_light = towards / reach[:, None]
    offset = 1e-4 * float(np.linalg.norm(np.subtract(*scene.bounds())))
    starts = points + to_light * offset
    o32, d32 = origins.astype(np.float32), directions.astype(np.float32)
    s32, l32 = starts.astype(np.float32), to_light.astype(np.float32)
    cases = {
        "wgshade primary": lambda: renderer.cast_rays(scene, origins, directions),
        "Embree primary": lambda: embree.run(o32, d32),
        "wgshade shadow": lambda: renderer.cast_rays(scene, starts, to_light, reach - offset,
                                                     any_hit=True),
        "Embree shadow": lambda: embree.run(s32, l32, dists=(reach - offset).astype(np.float32),
                                            query="OCCLUDED"),
    }
    times = interleaved_ms(cases, repeats)
    counts = {"primary": len(origins), "shadow": len(starts)}
    print(f"rays per second, {len(corners)} triangles, median of {repeats} rounds")
    for kind, count in counts.items():
        ours = count / (float(np.median(times[f"wgshade {kind}"])) / 1000.0)
        theirs = count / (float(np.median(times[f"Embree {kind}"])) / 1000.0)
        ratio = float(np.median(times[f"Embree {kind}"] / times[f"wgshade {kind}"]))
        print(f"{kind + ' rays':24s} wgshade {ours / 1e6:6.2f} M/s  Embree {theirs / 1e6:6.2f} M/s"
              f"  {ratio:.2f}x Embree")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--rayshade", help="a Rayshade binary, to time the same scene in it")
    parser.add_argument("--embree", action="store_true",
                        help="rays per second against Embree (the embreex package)")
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
    if args.embree:
        embree_rates(renderer, scene, args.repeats)
    big = icosphere(8)
    corners = big.vertices[big.faces].astype(np.float32)
    start = time.perf_counter()
    bvh.build(corners)
    print(f"{'BVH build, ' + str(len(corners)) + ' triangles':24s} "
          f"{time.perf_counter() - start:9.2f} s")


if __name__ == "__main__":
    main()
