"""`wgshade batch` with 1 and with 2 worker processes: 200 jobs at 512x512 (2 scenes x 4
modes x 5 specular powers x 5 frames of an orbiting light), timed end to end (workers
started, every picture encoded and written), alternating, into fresh folders.

    .venv/bin/python benchmarks/batch.py [--repeats N] [--workers 1,2] [--size 512x512]
                                         [--scenes shipped|mesh]

`--scenes mesh` renders an 82k-triangle sphere (a PLY, framed) instead: 4 modes x 10 powers x
5 frames, each job heavier than the shipped scenes' mostly empty pictures.

Prints each run's seconds and jobs a second, each count's median, and the median of each
round's speed-up over 1 worker (the issue's target: 2 workers at least 1.6x faster). One
worker is timed twice, with lavapipe's threads (wgshade's choice for a lone worker on two
cores) and with LP_NUM_THREADS=0, and the speed-up is taken over the faster of the two.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from wgshade.batch.jobs import run_batch

SCENES = os.path.join(os.path.dirname(__file__), "..", "scenes")
MANIFESTS = {"shipped": """
[[job]]
input = ["{scenes}/four_modes.ray", "{scenes}/brass.ray"]
size = "{size}"
mode = ["wireframe", "flat", "gouraud", "phong"]
specpow = [2, 5, 10, 35, 100]
frames = 5
""", "mesh": """
[[job]]
input = "{folder}/sphere.ply"
size = "{size}"
mode = ["wireframe", "flat", "gouraud", "phong"]
specpow = [2, 4, 6, 8, 10, 20, 35, 50, 75, 100]
frames = 5
"""}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--size", default="512x512")
    parser.add_argument("--scenes", choices=tuple(MANIFESTS), default="shipped")
    args = parser.parse_args()
    counts = [int(count) for count in args.workers.split(",")]
    # (label, workers, LP_NUM_THREADS or None for wgshade's choice)
    runs = [(f"{count} worker(s)", count, None) for count in counts]
    runs.insert(1, ("1 worker, LP_NUM_THREADS=0", 1, "0"))
    with tempfile.TemporaryDirectory() as folder:
        manifest = os.path.join(folder, "jobs.toml")
        if args.scenes == "mesh":
            import trimesh

            trimesh.creation.icosphere(subdivisions=6).export(os.path.join(folder, "sphere.ply"))
        with open(manifest, "w") as stream:
            stream.write(MANIFESTS[args.scenes].format(scenes=os.path.abspath(SCENES),
                                                       size=args.size, folder=folder))
        seconds: dict[str, list[float]] = {label: [] for label, _, _ in runs}
        for round_number in range(args.repeats):
            for label, count, threads in runs:
                out = os.path.join(folder, f"out-{round_number}-{len(seconds[label])}-{count}"
                                   f"-{threads}")
                if threads is None:
                    os.environ.pop("LP_NUM_THREADS", None)
                else:
                    os.environ["LP_NUM_THREADS"] = threads   # the workers inherit it
                started = time.perf_counter()
                summary = run_batch(manifest, out, workers=count)
                elapsed = time.perf_counter() - started
                jobs = summary.count("rendered")
                assert jobs == 200 and not summary.failed, summary.line()
                seconds[label].append(elapsed)
                print(f"round {round_number + 1}: {label}: {elapsed:6.2f} s, "
                      f"{jobs / elapsed:5.1f} jobs/s", flush=True)
        os.environ.pop("LP_NUM_THREADS", None)
    for label in seconds:
        print(f"{label}: median {statistics.median(seconds[label]):.2f} s")
    singles = [min(a, b) for a, b in zip(seconds[runs[0][0]], seconds[runs[1][0]])]
    for label, count, _ in runs[2:]:
        ratios = [single / other for single, other in zip(singles, seconds[label])]
        print(f"{label} vs the faster 1 worker: median speed-up "
              f"{statistics.median(ratios):.2f}x (rounds: {', '.join(f'{r:.2f}' for r in ratios)})")


if __name__ == "__main__":
    main()
