"""The command line: renders, and fails on bad input in one line with the right exit code."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from commands import assert_one_line_error, run
from paths import SCENES

from wgshade.formats.images import IMAGE_EXTENSIONS, write_image


@pytest.fixture(scope="module")
def sphere_obj(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("meshes") / "sphere.obj"
    trimesh.creation.icosphere(subdivisions=3).export(str(path))
    return str(path)


def test_render_a_mesh_file(sphere_obj, tmp_path):
    out = tmp_path / "sphere.png"
    env = {key: value for key, value in os.environ.items() if key != "XDG_RUNTIME_DIR"}
    result = run("render", sphere_obj, "-o", str(out), "--mode", "gouraud", "--size", "120x80",
                 env=env)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""  # no loader warning about XDG_RUNTIME_DIR, nothing else
    image = iio.imread(out)
    assert image.shape == (80, 120, 4)
    centre = image[30:50, 50:70, :3].astype(int)
    assert centre.sum(axis=-1).min() > 30  # the framed mesh fills the middle
    assert (image[0, 0, :3] == 0).all()     # and leaves the corner as background


def test_missing_mesh(tmp_path):
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", str(tmp_path / "nope.obj"), "-o", str(out)), 2, "nope.obj")
    assert not out.exists()


def test_unknown_mode(sphere_obj, tmp_path):
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", sphere_obj, "-o", str(out), "--mode", "toon"), 2, "toon")
    assert not out.exists()


@pytest.mark.parametrize("size", ["0x10", "10x-3", "abc"])
def test_bad_size(sphere_obj, tmp_path, size):
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", sphere_obj, "-o", str(out), f"--size={size}"), 2)
    assert not out.exists()


def test_absurd_size_is_refused_before_any_work(sphere_obj, tmp_path):
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", sphere_obj, "-o", str(out), "--size", "100000x100000"),
                          2, "too large")


def test_non_finite_vertices(tmp_path):
    mesh = tmp_path / "bad.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n")
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", str(mesh), "-o", str(out)), 2, "finite")
    assert not out.exists()


def test_unreadable_mesh_file(tmp_path):
    mesh = tmp_path / "garbage.ply"
    mesh.write_bytes(b"ply\nformat nonsense\n\x00\x01\x02")
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", str(mesh), "-o", str(out)), 2, "garbage.ply")
    assert not out.exists()


def test_failure_leaves_an_existing_output_untouched(tmp_path):
    out = tmp_path / "keep.png"
    out.write_bytes(b"precious")
    result = run("render", str(tmp_path / "missing.stl"), "-o", str(out))
    assert result.returncode == 2
    assert out.read_bytes() == b"precious"
    assert sorted(os.listdir(tmp_path)) == ["keep.png"]


def test_unsupported_output_format(sphere_obj, tmp_path):
    assert_one_line_error(run("render", sphere_obj, "-o", str(tmp_path / "x.xyz")), 2, ".xyz")


def test_no_vulkan_driver_says_what_to_install(sphere_obj, tmp_path):
    env = os.environ.copy()
    env["VK_DRIVER_FILES"] = env["VK_ICD_FILENAMES"] = str(tmp_path / "no-driver.json")
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", sphere_obj, "-o", str(out), env=env), 1,
                          "mesa-vulkan-drivers")
    assert not out.exists()


def test_info_names_the_adapter():
    result = run("info")
    assert result.returncode == 0, result.stderr
    assert "adapter:" in result.stdout and "wgpu: 0.32" in result.stdout


def test_help_is_quick_to_import():
    result = subprocess.run([sys.executable, "-X", "importtime", "-m", "wgshade", "--help"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0
    imported = result.stderr
    for heavy in ("wgpu", "trimesh", "imageio", "PIL"):
        assert f" {heavy}\n" not in imported and f"| {heavy}\n" not in imported, heavy


def test_demo_writes_the_figures(tmp_path):
    folder = tmp_path / "demo"
    result = run("demo", str(folder))
    assert result.returncode == 0, result.stderr
    page = (folder / "index.html").read_text()
    assert result.stderr == ""
    for name in ("four_modes.png", "p0_triangle.png", "p0_profile.png", "spheres.png",
                 "brass.png", "attenuation.png", "specular.png", "moving.png",
                 "moving_light.gif", "moving_eye.gif", "normalise.png", "interpolation.png",
                 "physical.png", "fresnel.png", "albedo.png", "fresnel_spheres.png",
                 "energy.png", "staircase.png",
                 "orientation.png",
                 "mach_bands.png", "curves.png"):
        assert name in page
        image = iio.imread(folder / name, index=None) if name.endswith(".gif") \
            else iio.imread(folder / name)
        assert image.shape[-3] > 100 and image.shape[0] == (24 if name.endswith(".gif")
                                                            else image.shape[0])
    sheet = iio.imread(folder / "four_modes.png")
    assert np.unique(sheet.reshape(-1, sheet.shape[-1]), axis=0).shape[0] > 50




@pytest.mark.parametrize("name", sorted(n for n in os.listdir(SCENES) if n.endswith(".ray")))
def test_every_scene_in_scenes_renders(name, tmp_path):
    out = tmp_path / "scene.png"
    result = run("render", os.path.join(SCENES, name), "-o", str(out), "--size", "96x64")
    assert result.returncode == 0, result.stderr
    image = iio.imread(out)
    assert image.shape == (64, 96, 4) and image[..., :3].max() > 0


def test_flags_override_the_scene_file(tmp_path):
    scene = os.path.join(SCENES, "p0_triangle.ray")
    phong, gouraud = tmp_path / "phong.png", tmp_path / "gouraud.png"
    assert run("render", scene, "-o", str(phong)).returncode == 0
    assert run("render", scene, "-o", str(gouraud), "--mode", "gouraud").returncode == 0
    assert not np.array_equal(iio.imread(phong), iio.imread(gouraud))


def test_a_broken_scene_file_names_file_line_and_column(tmp_path):
    scene = tmp_path / "broken.ray"
    scene.write_text("eyep 0 -5 0\nsphere 1 0 0 0\nsphere 1 0 oops 0\n")
    out = tmp_path / "x.png"
    assert_one_line_error(run("render", str(scene), "-o", str(out)), 2,
                          f"{scene}:3:12:", "oops")
    assert not out.exists()


def test_the_same_scene_gives_the_same_bytes_in_another_process(tmp_path):
    scene = os.path.join(SCENES, "several_lights.ray")
    outputs = []
    for name in ("a.png", "b.png"):
        out = tmp_path / name
        assert run("render", scene, "-o", str(out), "--size", "80x80").returncode == 0
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1]


def test_rendering_from_another_thread_and_a_second_renderer():
    import threading

    from wgshade.formats.rayfile import load_scene
    from wgshade.renderer import Renderer

    scene = load_scene(os.path.join(SCENES, "p0_triangle.ray"))
    here = Renderer().render(scene)
    results = {}
    thread = threading.Thread(target=lambda: results.setdefault("image", Renderer().render(scene)))
    thread.start()
    thread.join(timeout=120)
    assert np.array_equal(results["image"], here)


def test_a_lost_device_is_reported_clearly():
    from wgshade.formats.rayfile import load_scene
    from wgshade.gpu.device import DeviceError, create_device
    from wgshade.renderer import Renderer

    scene = load_scene(os.path.join(SCENES, "p0_triangle.ray"))
    renderer = Renderer(device=create_device())
    renderer.render(scene)
    renderer.device.device.destroy()
    with pytest.raises(DeviceError, match="lost"):
        renderer.render(scene)
    assert Renderer(device=create_device()).render(scene).shape == (256, 256, 4)


def test_a_killed_render_leaves_no_partial_file_and_harms_no_existing_one(tmp_path):
    import signal
    import time

    out = tmp_path / "big.png"
    out.write_bytes(b"the picture from before")
    process = subprocess.Popen([sys.executable, "-m", "wgshade", "render",
                                os.path.join(SCENES, "several_lights.ray"), "-o", str(out),
                                "--size", "8192x8192"], stderr=subprocess.DEVNULL)
    time.sleep(2.0)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    assert out.read_bytes() == b"the picture from before"
    assert [p.name for p in tmp_path.iterdir() if not p.name.startswith(".wgshade-")] == ["big.png"]


@pytest.mark.parametrize("extension", IMAGE_EXTENSIONS)
def test_every_listed_output_format_is_written_and_reads_back(tmp_path, extension):
    image = np.zeros((24, 32, 4), np.uint8)
    image[..., 0] = np.arange(32, dtype=np.uint8)[None, :] * 8
    image[..., 1] = np.arange(24, dtype=np.uint8)[:, None] * 10
    image[..., 3] = 255
    path = tmp_path / f"picture{extension}"
    write_image(str(path), image)
    back = iio.imread(path)
    assert back.shape[:2] == (24, 32)
    lossy = extension in (".jpg", ".jpeg")
    assert np.abs(back[..., :3].astype(int) - image[..., :3]).max() <= (40 if lossy else 0)


def test_version_prints_the_package_version():
    import wgshade

    result = run("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"wgshade {wgshade.__version__}"


def test_dash_writes_the_png_to_standard_output(sphere_obj, tmp_path):
    on_disk = tmp_path / "s.png"
    assert run("render", sphere_obj, "-o", str(on_disk), "--size", "48x40").returncode == 0
    piped = subprocess.run([sys.executable, "-m", "wgshade", "render", sphere_obj, "-o", "-",
                            "--size", "48x40"], capture_output=True, timeout=120)
    assert piped.returncode == 0, piped.stderr
    assert piped.stdout.startswith(b"\x89PNG")
    assert np.array_equal(iio.imread(piped.stdout, extension=".png"), iio.imread(on_disk))


def test_a_directory_given_as_input_says_it_is_a_directory(tmp_path):
    assert_one_line_error(run("render", str(tmp_path), "-o", str(tmp_path / "x.png")), 2,
                          "is a directory")
    folder = tmp_path / "scene.ray"
    folder.mkdir()
    assert_one_line_error(run("render", str(folder), "-o", str(tmp_path / "x.png")), 2,
                          "is a directory")


def test_flags_that_do_nothing_here_say_so(sphere_obj, tmp_path):
    out = str(tmp_path / "x.png")
    cases = [(["--all-edges"], "--all-edges is for the wire frame"),
             (["--line-width", "3"], "--line-width is for the wire frame"),
             (["--tessellation", "2,8"], "--tessellation is for scene files"),
             (["--mode", "flat", "--interpolation", "screen"], "does nothing in flat mode"),
             (["--maxdepth", "3"], "--maxdepth is for the trace mode"),
             (["--fresnel", "schlick"], "--fresnel is for the physical model"),
             (["--elements", "2"], "--elements is for radiosity"),
             (["--mode", "wireframe", "--specpow", "20"], "--specpow does nothing in the wire")]
    for flags, words in cases:
        result = run("render", sphere_obj, "-o", out, "--size", "32x32", *flags)
        assert result.returncode == 0 and words in result.stderr, (flags, result.stderr)
    result = run("render", os.path.join(SCENES, "p0_triangle.ray"), "-o", out, "--view", "top")
    assert result.returncode == 0 and "--view frames bare mesh files" in result.stderr
    quiet = run("render", sphere_obj, "-o", out, "--size", "32x32", "--mode", "wireframe",
                "--all-edges", "--line-width", "2")
    assert quiet.returncode == 0 and quiet.stderr == ""
    quiet = run("render", sphere_obj, "-o", out, "--size", "32x32", "--mode", "trace",
                "--maxdepth", "2", "--model", "physical", "--fresnel", "schlick")
    assert quiet.returncode == 0 and quiet.stderr == "", quiet.stderr


def test_line_width_and_wire_colour_draw_the_wire_frame(sphere_obj, tmp_path):
    images = {}
    for width in ("0.75", "3"):
        out = tmp_path / f"w{width}.png"
        result = run("render", sphere_obj, "-o", str(out), "--mode", "wireframe", "--size",
                     "128x128", "--line-width", width, "--wire-colour", "1,0.5,0")
        assert result.returncode == 0, result.stderr
        images[width] = iio.imread(out)[..., :3].astype(int)
    for image in images.values():
        drawn = image.max(axis=-1) > 0
        assert np.all(image[drawn][:, 2] == 0)                          # no blue
        assert np.all(np.abs(image[drawn][:, 1] * 2 - image[drawn][:, 0]) <= 2)   # half green
    assert (images["3"].max(axis=-1) > 0).sum() > 2 * (images["0.75"].max(axis=-1) > 0).sum()


def test_up_and_view_show_a_z_up_cone_standing(tmp_path):
    cone = tmp_path / "cone.ply"
    trimesh.creation.cone(radius=1.0, height=2.0, sections=48).export(str(cone))  # apex at +z
    out = tmp_path / "cone.png"
    result = run("render", str(cone), "-o", str(out), "--up", "z", "--view", "front",
                 "--size", "120x120")
    assert result.returncode == 0, result.stderr
    covered = iio.imread(out)[..., :3].max(axis=-1) > 0
    rows = np.flatnonzero(covered.any(axis=1))
    top, bottom = rows.min(), rows.max()
    width_near_top = covered[top + (bottom - top) // 8].sum()
    width_near_bottom = covered[bottom - (bottom - top) // 8].sum()
    assert width_near_top < 0.4 * width_near_bottom          # apex up, base down
    assert bottom - top > 100                                # framed to fill the picture
    seen_from_apex = tmp_path / "apex.png"
    assert run("render", str(cone), "-o", str(seen_from_apex), "--up", "z", "--view", "top",
               "--size", "120x120").returncode == 0
    disc = iio.imread(seen_from_apex)[..., :3].max(axis=-1) > 0
    assert abs(int(disc.any(axis=1).sum()) - int(disc.any(axis=0).sum())) <= 2  # a round disc


def test_eye_look_and_fov_move_the_camera(sphere_obj, tmp_path):
    def covered(*flags: str) -> int:
        out = tmp_path / "c.png"
        result = run("render", sphere_obj, "-o", str(out), "--size", "96x96", *flags)
        assert result.returncode == 0, result.stderr
        return int((iio.imread(out)[..., :3].max(axis=-1) > 0).sum())

    framed = covered()
    assert covered("--eye", "0,0,20", "--look", "0,0,0") < framed / 4
    assert covered("--fov", "20") == pytest.approx(framed, rel=0.1)   # framing follows the fov
    scene = os.path.join(SCENES, "p0_triangle.ray")
    narrow, wide = tmp_path / "n.png", tmp_path / "w.png"
    assert run("render", scene, "-o", str(narrow), "--fov", "20").returncode == 0
    assert run("render", scene, "-o", str(wide), "--fov", "60").returncode == 0
    assert (iio.imread(narrow)[..., :3].max(axis=-1) > 0).sum() > \
        2 * (iio.imread(wide)[..., :3].max(axis=-1) > 0).sum()


def test_crease_flag_and_its_errors(tmp_path):
    cube = tmp_path / "cube.obj"
    trimesh.creation.box().export(str(cube))
    pictures = {}
    for crease in ("60", "none"):
        out = tmp_path / f"cube-{crease}.png"
        result = run("render", str(cube), "-o", str(out), "--mode", "gouraud", "--crease", crease,
                     "--size", "64x64")
        assert result.returncode == 0, result.stderr
        pictures[crease] = iio.imread(out).astype(int)
    assert np.abs(pictures["60"] - pictures["none"]).max() > 20
    assert_one_line_error(run("render", str(cube), "-o", str(tmp_path / "x.png"), "--crease",
                              "200"), 2, "crease")


def test_a_ply_of_triangle_strips_is_read(tmp_path):
    strips = tmp_path / "strips.ply"
    grid = [(x, y, 0.0) for y in range(3) for x in range(3)]
    strips.write_text("ply\nformat ascii 1.0\nelement vertex 9\nproperty float x\n"
                      "property float y\nproperty float z\nelement tristrips 1\n"
                      "property list int int vertex_indices\nend_header\n"
                      + "".join(f"{x} {y} {z}\n" for x, y, z in grid)
                      + "13 0 3 1 4 2 5 -1 3 6 4 7 5 8\n")
    from wgshade.formats.meshes import load_mesh_file
    from wgshade.geometry.mesh import face_normals

    mesh = load_mesh_file(str(strips))
    assert len(mesh.faces) == 8
    normals = face_normals(mesh.vertices, mesh.faces)
    assert np.all(np.abs(normals[:, 2]) > 0.99) and len(np.unique(np.sign(normals[:, 2]))) == 1
    assert run("render", str(strips), "-o", str(tmp_path / "s.png")).returncode == 0


def test_gif_frames_share_a_full_palette_and_still_regions_do_not_flicker(tmp_path):
    from wgshade.figures.tools import write_animation

    ramp = np.tile(np.linspace(0, 255, 160)[None, :, None], (64, 1, 3))   # a smooth grey ramp
    frames = []
    for step in range(8):
        frame = np.zeros((128, 160, 4), np.uint8)
        frame[..., 3] = 255
        frame[:64, :, :3] = np.round(ramp)                                # still, every frame
        warm = np.clip(ramp * (0.4 + 0.08 * step) * np.array([1.0, 0.7, 0.4]), 0, 255)
        frame[64:, :, :3] = np.round(warm)                                # moving colours
        frames.append(frame)
    path = tmp_path / "ramp.gif"
    assert write_animation(str(path), iter(frames), 10.0) == 8
    read = iio.imread(path, index=None)[..., :3].astype(int)
    assert read.shape[:3] == (8, 128, 160)
    first = read[0].reshape(-1, 3)
    assert len(np.unique(first, axis=0)) > 64     # a real palette (imageio's own gave 23)
    for frame, source in zip(read, frames):
        assert np.array_equal(frame[:64], read[0][:64])                  # no flicker
        error = np.abs(frame - source[..., :3].astype(int))
        assert error.max() <= 10 and error.mean() < 2                    # and close


def test_radiosity_from_the_command_line_and_its_bad_values(tmp_path):
    scene = tmp_path / "box.ray"
    scene.write_text("radiosity 0.5\nsurface lamp emit 1 1 1 diffuse 0 0 0 specular 0 0 0\n"
                     "surface wall diffuse 0.5 0.5 0.5 specular 0 0 0\n"
                     "eyep 0.5 0.5 0.9 lookp 0.5 0.5 0 up 0 1 0 fov 40 screen 32 32\n"
                     "poly wall 0 0 0 1 0 0 1 1 0 0 1 0\n"
                     "poly lamp 0 0 1 0 1 1 1 1 1 1 0 1\n")
    out = tmp_path / "box.png"
    result = run("render", str(scene), "-o", str(out), "--mode", "flat")
    assert result.returncode == 0, result.stderr
    import imageio.v3 as iio

    # the floor's middle, a unit under a unit square lamp: rho F = 0.5 x 0.2395 = 30.5 levels
    # (F from a point under a square's centre: four times the corner's closed form)
    half = 0.5 / math.sqrt(1.25)
    corner = (2 * half * math.atan(half)) / (2 * math.pi)
    assert abs(int(iio.imread(out)[16, 16, 0]) - 255 * 0.5 * 4 * corner) <= 1.5
    for flags, words in ((["--patch-size", "0"], "patch size"), (["--residual", "2"], "residual"),
                         (["--elements", "3"], "elements"),
                         (["--mode", "wireframe"], "wire frame")):
        bad = tmp_path / "bad.png"
        assert_one_line_error(run("render", str(scene), "-o", str(bad), *flags), 2, words)
        assert not bad.exists()


def test_an_array_output_to_standard_output_is_refused(sphere_obj, tmp_path):
    """`--depth -` wrote a PNG into a file named '-'; standard output is the picture's."""
    for flags in (["--depth", "-"], ["-o", "-", "--ids", "-"]):
        outputs = flags if "-o" in flags else ["-o", str(tmp_path / "p.png"), *flags]
        result = run("render", sphere_obj, *outputs, "--size", "32x32")
        assert_one_line_error(result, 2, "standard output", flags[-2])
        assert not os.path.exists("-") and not (tmp_path / "p.png").exists()
