"""wgshade inside other programs: other wgpu users in the process, and threads."""

from __future__ import annotations

import os
import subprocess
import sys
import threading

import numpy as np
from paths import ROOT

import wgshade
from scenes import sphere_scene
from wgshade.renderer import Renderer
from wgshade.scene.lights import Light


def _run_python(code: str) -> subprocess.CompletedProcess[str]:
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [ROOT, os.path.join(ROOT, "tests"), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=240, env=environment, cwd=ROOT)


def test_wgshade_works_after_another_wgpu_user_made_the_instance():
    result = _run_python("""
import wgpu
other = wgpu.gpu.request_adapter_sync()          # makes wgpu's one instance, all backends
import numpy as np, wgshade
from scenes import sphere_scene
renderer = wgshade.Renderer()
image = wgshade.render(sphere_scene(size=48))
assert renderer.device.adapter.info["backend_type"] == "Vulkan"
assert image[..., :3].max() > 0
again = wgpu.gpu.request_adapter_sync()          # and the other user goes on afterwards
assert again is not None
device = again.request_device_sync()
print("ok", image.shape)
""")
    assert result.returncode == 0, result.stderr
    assert "ok (48, 48, 4)" in result.stdout


def test_an_instance_without_vulkan_is_reported_in_one_line():
    result = _run_python("""
from wgpu.backends.wgpu_native.extras import set_instance_extras
set_instance_extras(backends=["GL"])
import wgpu
wgpu.gpu.enumerate_adapters_sync()
from wgshade.gpu.device import DeviceError, create_device
try:
    create_device()
except DeviceError as error:
    print("refused:", error)
""")
    assert result.returncode == 0, result.stderr
    refusal = [line for line in result.stdout.splitlines() if line.startswith("refused:")]
    assert len(refusal) == 1 and "Vulkan" in refusal[0] and "instance" in refusal[0]


def _frames(render: object, count: int, offset: int) -> list[np.ndarray]:
    frames = []
    for index in range(count):
        scene = sphere_scene([Light.point((3.0, -4.0, 2.0 + (index + offset) % 5))], size=64)
        mode = ("phong", "flat", "gouraud", "wireframe")[(index + offset) % 4]
        frames.append(render(scene, mode=mode))  # type: ignore[operator]
    return frames


def _in_threads(jobs: list[object], count: int) -> tuple[list[list[np.ndarray]], list[str]]:
    results: list[list[np.ndarray]] = [[] for _ in jobs]
    errors: list[str] = []

    def work(slot: int, render: object) -> None:
        try:
            results[slot] = _frames(render, count, slot)
        except Exception as error:  # reported by the test, never swallowed
            errors.append(repr(error))

    threads = [threading.Thread(target=work, args=(slot, render))
               for slot, render in enumerate(jobs)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=300)
    return results, errors


def test_threads_sharing_the_default_renderer_and_one_renderer_get_their_own_pictures():
    shared = Renderer()
    jobs: list[object] = [wgshade.render, wgshade.render, shared.render, shared.render,
                          Renderer().render]
    results, errors = _in_threads(jobs, 24)
    assert errors == []
    alone = Renderer()
    for slot, frames in enumerate(results):
        assert len(frames) == 24
        for frame, expected in zip(frames, _frames(alone.render, 24, slot)):
            assert np.array_equal(frame, expected)


def test_sequence_normalisation_keeps_its_divisor_while_other_threads_draw():
    renderer = Renderer()
    scenes = [sphere_scene([Light.point((3.0, -4.0, 5.0), colour=(3.0, 2.0, 1.0))], size=64)
              for _ in range(6)]
    for index, scene in enumerate(scenes):
        scene.lights[0].colour = (1.0 + index, 2.0, 1.0)
    expected = list(Renderer().frames(scenes, normalise="sequence"))
    stop = threading.Event()

    def other_frames() -> None:
        while not stop.is_set():
            renderer.render(sphere_scene(size=64), normalise="frame")

    other = threading.Thread(target=other_frames)
    other.start()
    try:
        got = []
        for frame in renderer.frames(scenes, normalise="sequence"):
            got.append(frame)
            renderer.render(sphere_scene(size=64), normalise="frame")  # between two frames
    finally:
        stop.set()
        other.join(timeout=120)
    assert all(np.array_equal(a, b) for a, b in zip(got, expected))
    # the divisor is the sequence's: the last (brightest) frame reaches 255, the first not
    assert got[-1][..., :3].max() == 255 and got[0][..., :3].max() < 255
