"""The explorer end to end: requests to `wgshade serve`'s render action, each with the light
moved, timed from the request sent to its picture's pixels read, as a page would see them
(gzip asked for, as a browser does; the answer's RGBA rows, nothing else to decode).

    .venv/bin/python benchmarks/explorer.py [--frames N] [--size 512] [--mode phong]

Prints the median and 90th percentile of the round trip and the frames a second they allow
(the issue's target: at least 20 a second at 512x512 in Phong), beside the render alone.
"""

from __future__ import annotations

import argparse
import gzip
import json
import os
import statistics
import threading
import time
import urllib.request

import numpy as np

from wgshade.serve.explorer import Explorer
from wgshade.serve.server import ExplorerServer

SCENE = os.path.join(os.path.dirname(__file__), "..", "scenes", "four_modes.ray")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--frames", type=int, default=100)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--mode", default="phong")
    args = parser.parse_args()
    server = ExplorerServer(("127.0.0.1", 0), Explorer(SCENE, size=(args.size, args.size)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    host, port = server.server_address[:2]
    url = f"http://{host}:{port}/api/render?session=bench"
    round_trips, renders = [], []
    for frame in range(args.frames + 5):
        settings = {"mode": args.mode, "compare": "none",
                    "light": [4.0 - 0.05 * frame, -6.0, 5.0]}
        body = json.dumps({"seq": frame, "settings": settings}).encode()
        started = time.perf_counter()
        request = urllib.request.Request(url, data=body, headers={"Accept-Encoding": "gzip"})
        with urllib.request.urlopen(request) as answer:
            frame_body = gzip.decompress(answer.read())
        length = int.from_bytes(frame_body[:4], "little")
        pane = json.loads(frame_body[4:4 + length])["panes"][0]
        picture = np.frombuffer(frame_body, np.uint8, pane["width"] * pane["height"] * 4,
                                4 + length).reshape(pane["height"], pane["width"], 4)
        assert picture[..., 3].min() == 255
        elapsed = time.perf_counter() - started
        began = time.perf_counter()
        server.sessions.get("bench").render()   # the page's own settings, rendered again
        if frame >= 5:   # after the pipelines are built
            round_trips.append(elapsed)
            renders.append(time.perf_counter() - began)
    server.shutdown()
    median = statistics.median(round_trips)
    slow = sorted(round_trips)[int(0.9 * len(round_trips))]
    print(f"{args.size}x{args.size} {args.mode}: round trip median {median * 1e3:.1f} ms "
          f"({1 / median:.0f} frames/s), 90th percentile {slow * 1e3:.1f} ms; "
          f"render alone {statistics.median(renders) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
