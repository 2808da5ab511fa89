"""`wgshade batch` with 1 and with 2 worker processes: 200 jobs at 512x512 (2 scenes x 4
modes x 5 specular powers x 5 frames of an orbiting light), timed end to end (workers
started, every picture encoded and written), alternating, into fresh folders.

    .venv/bin/python benchmarks/batch.py [--repeats N] [--workers 1,2] [--size 512x512]

Prints each run's seconds and jobs a second, each count's median, and the median of each
round's speed-up over 1 worker (the issue's target: 2 workers at least 1.6x faster).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from wgshade.batch import run_batch

SCENES = os.path.join(os.path.dirname(__file__), "..", "scenes")
MANIFEST = """
[[job]]
input = ["{scenes}/four_modes.ray", "{scenes}/brass.ray"]
size = "{size}"
mode = ["wireframe", "flat", "gouraud", "phong"]
specpow = [2, 5, 10, 35, 100]
frames = 5
"""


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", default="1,2")
    parser.add_argument("--size", default="512x512")
    args = parser.parse_args()
    counts = [int(count) for count in args.workers.split(",")]
    with tempfile.TemporaryDirectory() as folder:
        manifest = os.path.join(folder, "jobs.toml")
        with open(manifest, "w") as stream:
            stream.write(MANIFEST.format(scenes=os.path.abspath(SCENES), size=args.size))
        seconds: dict[int, list[float]] = {count: [] for count in counts}
        for round_number in range(args.repeats):
            for count in counts:
                out = os.path.join(folder, f"out-{round_number}-{count}")
                started = time.perf_counter()
                summary = run_batch(manifest, out, workers=count)
                elapsed = time.perf_counter() - started
                jobs = summary.count("rendered")
                assert jobs == 200 and not summary.failed, summary.line()
                seconds[count].append(elapsed)
                print(f"round {round_number + 1}: {count} worker(s): {elapsed:6.2f} s, "
                      f"{jobs / elapsed:5.1f} jobs/s", flush=True)
    for count in counts:
        print(f"{count} worker(s): median {statistics.median(seconds[count]):.2f} s")
    base = counts[0]
    for count in counts[1:]:
        ratios = [b / c for b, c in zip(seconds[base], seconds[count])]
        print(f"{count} workers vs {base}: median speed-up {statistics.median(ratios):.2f}x "
              f"(rounds: {', '.join(f'{r:.2f}' for r in ratios)})")


if __name__ == "__main__":
    main()
