"""wgshade batch: manifests expanded to jobs, each picture what `wgshade render` writes, on
local workers and a local Dask cluster; resuming, failures, and killed workers."""

from __future__ import annotations

import json
import os
import shutil
import socket
from dataclasses import replace

import batch_helpers
import imageio.v3 as iio
import numpy as np
import pytest
from paths import SCENES

from wgshade.batch.jobs import (
    JOB_KEY,
    MAX_ATTEMPTS,
    read_manifest,
    run_batch,
    run_local,
    up_to_date,
)
from wgshade.cli import main
from wgshade.figures.tools import orbit
from wgshade.scene.errors import InputError

SIZE = "64x48"


@pytest.fixture
def suite(tmp_path):
    """Two shipped scenes copied beside a manifest of 29 jobs: 2 scenes x 3 modes x 2
    powers, a 4-frame animation normalised as a sequence, a still with sequence, and a
    broken scene."""
    for name in ("brass.ray", "four_modes.ray"):
        shutil.copy(os.path.join(SCENES, name), tmp_path / name)
    (tmp_path / "broken.ray").write_text("light 1 point 0 0\n")
    (tmp_path / "jobs.toml").write_text(f"""
[defaults]
size = "{SIZE}"

[[job]]
input = ["brass.ray", "four_modes.ray"]
mode = ["flat", "gouraud", "phong"]
specpow = [4, 30]
specular = "blinn"

[[job]]
name = "orbit-{{frame}}"
input = "four_modes.ray"
frames = 4
orbit = "eye"
normalise = "sequence"

[[job]]
input = "brass.ray"
name = "still"
normalise = "sequence"
eye = [0, -40, 6]

[[job]]
input = "broken.ray"
""")
    return tmp_path


def single_render(argv: list[str], path: str) -> np.ndarray:
    assert main(["render", *argv, "-o", path]) == 0
    return iio.imread(path)


def test_manifest_expands_sweeps_and_frames(suite):
    jobs = read_manifest(str(suite / "jobs.toml"), str(suite / "out"))
    assert len(jobs) == 2 * 3 * 2 + 4 + 1 + 1
    names = [job.name for job in jobs]
    assert names[0] == "brass-mode_flat-specpow_4"
    assert "four_modes-mode_phong-specpow_30" in names
    assert names[12:16] == ["orbit-0", "orbit-1", "orbit-2", "orbit-3"]
    assert len(set(names)) == len(names)
    assert jobs[12].argv[-5:] == ("--frames", "4", "--frame", "0", "--orbit-eye")
    assert jobs[12].sequence is not None and jobs[12].sequence == jobs[15].sequence
    assert jobs[16].sequence is None   # a still's sequence is its own picture
    assert "--eye" in jobs[16].argv and "0,-40,6" in jobs[16].argv
    # the same manifest in JSON gives the same jobs
    document = {"defaults": {"size": SIZE}, "job": [{"input": ["brass.ray"], "mode": "flat"}]}
    (suite / "jobs.json").write_text(json.dumps(document))
    (suite / "one.toml").write_text(f'[defaults]\nsize = "{SIZE}"\n[[job]]\n'
                                    'input = "brass.ray"\nmode = "flat"\n')
    from_json = read_manifest(str(suite / "jobs.json"), "out")
    assert from_json == read_manifest(str(suite / "one.toml"), "out")


@pytest.mark.parametrize("table, words", [
    ('input = "brass.ray"\nspecpower = 3', ["job table 1", "'specpower'"]),
    ('input = "brass.ray"\nmode = "gouraudd"', ["job table 1", "gouraudd"]),
    ('mode = "flat"', ["no input"]),
    ('input = "brass.ray"\ndepth = "d.npy"', ["pictures only"]),
    ('input = "brass.ray"\nframes = 0', ["frames"]),
    ('input = "brass.ray"\nframes = 3\nframe = 5', ["frame 5"]),
    ('input = "brass.ray"\nall_edges = "yes"', ["switch"]),
    ('input = ["brass.ray", "x/brass.ray"]', ["two jobs are named 'brass'"]),
])
def test_bad_manifests_are_refused_naming_the_table(suite, table, words):
    (suite / "bad.toml").write_text("[[job]]\n" + table + "\n")
    with pytest.raises(InputError) as caught:
        read_manifest(str(suite / "bad.toml"), "out")
    for word in words:
        assert word in str(caught.value)
    assert str(caught.value).startswith(str(suite / "bad.toml"))


def test_batch_pictures_equal_single_renders_and_resume(suite, capsys):
    out = suite / "out"
    assert main(["batch", str(suite / "jobs.toml"), "-o", str(out), "--workers", "2",
                 "--quiet"]) == 1   # the broken scene fails; the others finish
    assert "job broken" in capsys.readouterr().err
    results = {entry["name"]: entry for entry in
               json.loads((out / "results.json").read_text())["jobs"]}
    assert len(results) == 18 and results["broken"]["status"] == "failed"
    assert "broken.ray" in results["broken"]["error"]
    assert not (out / "broken.png").exists()
    jobs = read_manifest(str(suite / "jobs.toml"), str(out))
    for job in jobs:
        if job.name == "broken":
            continue
        assert results[job.name]["status"] == "rendered"
        picture = iio.imread(job.output)
        single = single_render(list(job.argv), str(suite / "single.png"))
        assert np.array_equal(picture, single), job.command
        assert picture.std() > 0.5   # something is drawn
    # the sequence shares one divisor: the frames as one Renderer.frames() call gives them
    from wgshade.formats.rayfile import load_scene
    from wgshade.renderer import Renderer

    scene = load_scene(str(suite / "four_modes.ray"))
    scene = replace(scene, camera=scene.camera.with_size(64, 48))
    frames = list(Renderer().frames(orbit(scene, 4, "eye"), normalise="sequence"))
    for index, frame in enumerate(frames):
        assert np.array_equal(iio.imread(out / f"orbit-{index}.png"), frame)
    # a second run skips every finished job; a changed scene renders its jobs again
    assert main(["batch", str(suite / "jobs.toml"), "-o", str(out), "--workers", "1",
                 "--quiet"]) == 1
    statuses = [entry["status"] for entry in
                json.loads((out / "results.json").read_text())["jobs"]]
    assert statuses.count("skipped") == 17 and statuses.count("failed") == 1
    with open(suite / "brass.ray", "a") as stream:
        stream.write("\n/* changed */\n")
    (out / "orbit-2.png").unlink()
    summary = run_batch(str(suite / "jobs.toml"), str(out), workers=2)
    rendered = {result.name for result in summary.results if result.status == "rendered"}
    assert rendered == {job.name for job in jobs if job.argv[0].endswith("brass.ray")} | \
        {"orbit-2"}


def test_a_picture_is_stale_when_an_included_file_changes(tmp_path):
    (tmp_path / "lights.ray").write_text("light 1 point 0 -5 5\n")
    (tmp_path / "scene.ray").write_text('#include "lights.ray"\nsphere 1 0 0 0\n')
    (tmp_path / "jobs.toml").write_text('[[job]]\ninput = "scene.ray"\nsize = "32x32"\n')
    out = tmp_path / "out"
    summary = run_batch(str(tmp_path / "jobs.toml"), str(out), workers=1)
    assert [result.status for result in summary.results] == ["rendered"]
    from PIL import Image

    with Image.open(out / "scene.png") as picture:
        stamp = json.loads(picture.text[JOB_KEY])
    assert set(stamp["files"]) == {os.path.realpath(tmp_path / "lights.ray"),
                                   os.path.realpath(tmp_path / "scene.ray")}
    job = read_manifest(str(tmp_path / "jobs.toml"), str(out))[0]
    assert up_to_date(job, {})
    (tmp_path / "lights.ray").write_text("light 1 point 0 -5 6\n")
    assert not up_to_date(job, {})


def test_a_killed_worker_is_replaced_and_its_job_retried(suite):
    jobs = read_manifest(str(suite / "jobs.toml"), str(suite))[:6]
    jobs[2] = replace(jobs[2], name="die-once", output=str(suite / "die.png"))
    results = {result.name: result for result in run_local(batch_helpers.dies_once, jobs, 2)}
    assert set(results) == {job.name for job in jobs}
    assert all(result.status == "rendered" for result in results.values())
    assert os.path.exists(str(suite / "die.png") + ".died")
    results = {result.name: result for result in run_local(batch_helpers.always_dies, jobs, 2)}
    assert results["die-once"].status == "failed"
    assert f"died {MAX_ATTEMPTS} times" in results["die-once"].error
    assert all(result.status == "rendered" for name, result in results.items()
               if name != "die-once")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_batch_on_a_local_dask_cluster(suite):
    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, host="127.0.0.1",
                                  scheduler_port=_free_port()) as cluster:
        summary = run_batch(str(suite / "jobs.toml"), str(suite / "cluster"),
                            cluster=cluster.scheduler_address)
        assert [result.name for result in summary.failed] == ["broken"]
        assert summary.count("rendered") == 17
        jobs = read_manifest(str(suite / "jobs.toml"), str(suite / "cluster"))
        for job in jobs:
            if job.name != "broken":
                single = single_render(list(job.argv), str(suite / "single.png"))
                assert np.array_equal(iio.imread(job.output), single), job.command
        # a rerun renders nothing (the files its pictures record are the scenes' alone,
        # issue 36 item 9) ...
        again = run_batch(str(suite / "jobs.toml"), str(suite / "cluster"),
                          cluster=cluster.scheduler_address)
        assert (again.count("rendered"), again.count("skipped")) == (0, 17), [
            (result.name, sorted(result.files)) for result in again.results
            if result.status == "rendered"]
        # ... and a changed scene is loaded anew by the workers that hold it (item 10)
        with open(suite / "brass.ray", "a") as stream:
            stream.write("\nlight 0.6 point 0 -20 0\n")
        changed = run_batch(str(suite / "jobs.toml"), str(suite / "cluster"),
                            cluster=cluster.scheduler_address)
    brass = {job.name for job in jobs if job.argv[0].endswith("brass.ray")}
    assert {result.name for result in changed.results if result.status == "rendered"} == brass
    for job in jobs:
        if job.name in brass:
            single = single_render(list(job.argv), str(suite / "single.png"))
            assert np.array_equal(iio.imread(job.output), single), job.command


def test_no_vulkan_driver_stops_the_batch_in_one_line(suite):
    import subprocess
    import sys

    env = os.environ.copy()
    env["VK_DRIVER_FILES"] = env["VK_ICD_FILENAMES"] = str(suite / "no-driver.json")
    result = subprocess.run([sys.executable, "-m", "wgshade", "batch", str(suite / "jobs.toml"),
                             "-o", str(suite / "out"), "--workers", "2"], capture_output=True,
                            text=True, env=env, timeout=120)
    assert result.returncode == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wgshade: error:"), result.stderr
    assert "mesa-vulkan-drivers" in lines[0]
    assert [name for name in os.listdir(suite / "out") if name.endswith(".png")] == []


def test_render_flags_for_materials_and_frames(tmp_path):
    """The flags a manifest sweeps most: --material and --specpow on every object, and
    --frames N --frame I as `animate` would draw frame I."""
    from wgshade.formats.rayfile import load_scene
    from wgshade.renderer import Renderer
    from wgshade.scene.materials import BRASS

    path = os.path.join(SCENES, "brass.ray")
    scene = load_scene(path)
    scene = replace(scene, camera=scene.camera.with_size(64, 48))
    renderer = Renderer()
    surface = replace(BRASS["cbrass"], specpow=4.0)
    expected = renderer.render(replace(scene, objects=[replace(obj, material=surface)
                                                       for obj in scene.objects]))
    picture = single_render([path, "--size", SIZE, "--material", "cbrass", "--specpow", "4"],
                            str(tmp_path / "m.png"))
    assert np.array_equal(picture, expected)
    assert not np.array_equal(picture, renderer.render(scene))
    frames = list(renderer.frames(orbit(scene, 6, "eye"), normalise="sequence"))
    picture = single_render([path, "--size", SIZE, "--frames", "6", "--frame", "2",
                             "--orbit-eye", "--normalise", "sequence"], str(tmp_path / "f.png"))
    assert np.array_equal(picture, frames[2])
    assert main(["render", path, "--frame", "2", "-o", str(tmp_path / "x.png")]) == 2
    assert main(["render", path, "--frames", "3", "--frame", "3", "-o",
                 str(tmp_path / "x.png")]) == 2
    assert not (tmp_path / "x.png").exists()


def test_files_read_leaves_out_what_a_collection_opens_meanwhile(tmp_path):
    """Dask's memory monitor reads /proc/<pid>/statm from a gc callback, in whichever thread
    a collection interrupts: in the middle of a scene's loading, say (issue 36, item 9)."""
    import gc

    from wgshade.inputs.cache import files_read

    scene, other = tmp_path / "scene.ray", tmp_path / "monitor.txt"
    scene.write_text("sphere 1 0 0 0\n")
    other.write_text("not an input\n")

    def monitor(phase: str, info: dict) -> None:
        for path in (other, f"/proc/{os.getpid()}/statm"):
            with open(path, "rb") as stream:
                stream.read()

    gc.callbacks.append(monitor)
    try:
        with files_read() as files:
            scene.read_text()
            gc.collect()
    finally:
        gc.callbacks.remove(monitor)
    assert set(files) == {os.path.realpath(scene)}
    # a pseudo file read by the loading itself is no input either
    with files_read() as files, open(f"/proc/{os.getpid()}/statm", "rb") as stream:
        stream.read()
    assert set(files) == set()


BALL = """surface ball
ambient 0.1 0.1 0.1
diffuse {colour}
eyep 0 -5 0
lookp 0 0 0
light 1 point 2 -4 3
sphere ball 1 0 0 0
"""


def test_a_long_lived_worker_loads_a_changed_scene_anew(tmp_path):
    """A worker (here this process, as a Dask worker keeps one) that loaded a red scene
    renders it green once the file says green, and stamps the picture with the digest of
    what it loaded (issue 36, item 10)."""
    from wgshade.batch.jobs import run_job

    scene = tmp_path / "ball.ray"
    scene.write_text(BALL.format(colour="0.8 0 0"))
    (tmp_path / "jobs.toml").write_text(f'[[job]]\ninput = "ball.ray"\nsize = "{SIZE}"\n')
    job = read_manifest(str(tmp_path / "jobs.toml"), str(tmp_path / "out"))[0]
    red = run_job(job)
    scene.write_text(BALL.format(colour="0 0.8 0"))
    green = run_job(job)
    assert red.status == green.status == "rendered"
    expected = single_render(list(job.argv), str(tmp_path / "single.png"))
    assert expected[..., 1].max() > 100 and expected[..., 0].max() < 50   # green, not red
    assert np.array_equal(iio.imread(green.png), expected)
    os.makedirs(tmp_path / "out")
    (tmp_path / "out" / "ball.png").write_bytes(green.png)
    assert up_to_date(job, {})
    # a picture whose scene changed while it was loaded is not up to date: its stamp
    # holds the digest of the bytes loaded
    (tmp_path / "out" / "ball.png").write_bytes(red.png)
    assert not up_to_date(job, {})


def test_every_job_of_a_scene_records_its_warnings(tmp_path):
    """The jobs after a scene's first on a worker, which take the scene from its cache,
    record its warnings too; a trace job does not borrow the raster modes' (issue 36, item
    15)."""
    import warnings

    from wgshade.batch.jobs import run_job
    from wgshade.formats.rayfile import load_scene

    shutil.copy(os.path.join(SCENES, "brass.ray"), tmp_path / "brass.ray")
    (tmp_path / "jobs.toml").write_text(f'[[job]]\ninput = "brass.ray"\nsize = "{SIZE}"\n'
                                        'mode = ["flat", "gouraud", "phong", "trace"]\n'
                                        'specpow = [4, 30]\n')
    jobs = read_manifest(str(tmp_path / "jobs.toml"), str(tmp_path / "out"))

    def scene_warnings(mode: str) -> set[str]:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            load_scene(str(tmp_path / "brass.ray"), mode=mode)
        return {str(warning.message) for warning in caught}

    raster, traced = scene_warnings("phong"), scene_warnings("trace")
    assert len(raster) == 2 and not raster & traced
    for job in jobs:   # in a row, in this one process: every job after the first a cache hit
        result = run_job(job)
        assert result.status == "rendered", result.error
        expected = traced if "trace" in job.argv else raster
        assert expected <= set(result.warnings) and not (raster - expected) & set(
            result.warnings), (job.name, result.warnings)


def test_every_path_of_a_manifest_is_beside_the_manifest(tmp_path, monkeypatch):
    """`input` and `camera` both resolved against the manifest's folder, whatever the
    working folder (issue 36, item 11)."""
    folder = tmp_path / "shots"
    folder.mkdir()
    shutil.copy(os.path.join(SCENES, "four_modes.ray"), folder / "four_modes.ray")
    # eye (0, -5, 0) looking at the origin, OpenCV axes: x right, y down, z forward
    pose = [[1, 0, 0, 0], [0, 0, 1, -5], [0, -1, 0, 0], [0, 0, 0, 1]]
    (folder / "cam.json").write_text(json.dumps(
        {"width": 64, "height": 48, "fx": 60, "fy": 60, "cx": 31.5, "cy": 23.5,
         "camera_to_world": pose}))
    (folder / "jobs.toml").write_text('[[job]]\ninput = "four_modes.ray"\n'
                                      'camera = "cam.json"\n')
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    job = read_manifest(str(folder / "jobs.toml"), "out")[0]
    assert job.argv[job.argv.index("--camera") + 1] == str(folder / "cam.json")
    summary = run_batch(str(folder / "jobs.toml"), "out", workers=1)
    assert [result.status for result in summary.results] == ["rendered"], summary.results
    picture = iio.imread(elsewhere / "out" / "four_modes.png")
    expected = single_render([str(folder / "four_modes.ray"), "--camera",
                              str(folder / "cam.json")], str(tmp_path / "single.png"))
    assert picture.shape == (48, 64, 4) and np.array_equal(picture, expected)
    assert picture.std() > 0.5   # the sphere is in sight
