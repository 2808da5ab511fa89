"""Outputs beyond colour (depth, normals, object and face ids, positions) and the calibrated
and orthographic cameras, against the independent numpy ray caster of the tests."""

from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh
from reference import raycast, same_within

import wgshade
from scenes import PLASTIC, assert_matches, expected_pixels, sphere_scene
from wgshade.geometry.mesh import face_normals, vertex_normals
from wgshade.geometry.primitives import icosphere
from wgshade.model.illumination import normalise
from wgshade.renderer import Renderer
from wgshade.scene.camera import Camera
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene

WIDTH, HEIGHT = 120, 96
EYE = np.array([0.8, -5.5, 2.0])
LOOK = np.array([0.6, 0.0, 0.0])
ALL = ("colour", "depth", "normal", "object", "face", "position")


def look_at_basis(eye: np.ndarray, look: np.ndarray, up=(0.0, 0.0, 1.0)):
    forward = (look - eye) / np.linalg.norm(look - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    return right, np.cross(right, forward), forward


def box_mesh() -> Mesh:
    turn = trimesh.transformations.rotation_matrix(math.radians(30), (0, 0, 1))
    turn[:3, 3] = (1.7, 0.8, -0.2)
    return wgshade.mesh_from_trimesh(trimesh.creation.box(extents=(1.2, 1.2, 1.2), transform=turn))


def two_objects(camera: Camera, mode: str = "phong", **options) -> Scene:
    return Scene(objects=[Object(icosphere(2), PLASTIC), Object(box_mesh(), Material())],
                 lights=[Light.point((2.0, -3.0, 3.0))], camera=camera,
                 options=Scene().options.__class__(mode=mode, **options))


def fov_camera() -> Camera:
    return Camera(eye=tuple(EYE), look=tuple(LOOK), fov=42.0, width=WIDTH, height=HEIGHT)


INTRINSICS = (150.0, 140.0, 57.3, 50.1)


def camera_pose(kind: str, convention: str) -> np.ndarray:
    """The pose of the camera at EYE looking at LOOK, as `kind` and `convention` write it."""
    right, up, forward = look_at_basis(EYE, LOOK)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, -up, forward] if convention == "opencv"
                                   else [right, up, -forward])
    pose[:3, 3] = EYE
    if kind == "world_to_camera":
        pose = np.linalg.inv(pose)
    return pose


def intrinsics_camera(kind: str = "camera_to_world", convention: str = "opencv") -> Camera:
    return Camera.from_intrinsics(*INTRINSICS, WIDTH, HEIGHT, camera_pose(kind, convention),
                                  kind, convention)


def intrinsics_rays():
    """OpenCV's pinhole: pixel (i, j)'s centre is at (i, j); K^-1 (i, j, 1) in camera axes."""
    fx, fy, cx, cy = INTRINSICS
    i, j = np.meshgrid(np.arange(WIDTH, dtype=float), np.arange(HEIGHT, dtype=float))
    right, up, forward = look_at_basis(EYE, LOOK)
    directions = (((i - cx) / fx)[..., None] * right + ((j - cy) / fy)[..., None] * -up
                  + forward)
    return EYE, directions / np.linalg.norm(directions, axis=-1, keepdims=True)


VIEW_HEIGHT = 3.4


def orthographic_camera() -> Camera:
    return Camera(eye=tuple(EYE), look=tuple(LOOK), width=WIDTH, height=HEIGHT,
                  projection="orthographic", view_height=VIEW_HEIGHT)


def orthographic_rays(eye=EYE, look=LOOK, width=WIDTH, height=HEIGHT, view_height=VIEW_HEIGHT):
    right, up, forward = look_at_basis(eye, look)
    x = ((np.arange(width) + 0.5) / width * 2 - 1) * view_height / 2 * width / height
    y = (1 - (np.arange(height) + 0.5) / height * 2) * view_height / 2
    origins = eye + x[None, :, None] * right + y[:, None, None] * up
    return origins, np.broadcast_to(forward, origins.shape)


ORTHOGRAPHIC_INTRINSICS = (28.0, 28.0, 62.0, 45.5)   # pixels per unit, principal point


def orthographic_intrinsics_camera(kind: str = "camera_to_world",
                                   convention: str = "opencv") -> Camera:
    return Camera.from_intrinsics(*ORTHOGRAPHIC_INTRINSICS, WIDTH, HEIGHT,
                                  camera_pose(kind, convention), kind, convention,
                                  projection="orthographic")


def orthographic_intrinsics_rays():
    """The affine camera: pixel (i, j) sees the point ((i - cx) / fx, (j - cy) / fy, z) in
    OpenCV's camera axes, along z."""
    fx, fy, cx, cy = ORTHOGRAPHIC_INTRINSICS
    i, j = np.meshgrid(np.arange(WIDTH, dtype=float), np.arange(HEIGHT, dtype=float))
    right, up, forward = look_at_basis(EYE, LOOK)
    origins = EYE + ((i - cx) / fx)[..., None] * right + ((j - cy) / fy)[..., None] * -up
    return origins, np.broadcast_to(forward, origins.shape)


CAMERAS = {"fov": (fov_camera, lambda: None), "intrinsics": (intrinsics_camera, intrinsics_rays),
           "orthographic": (orthographic_camera, orthographic_rays),
           "orthographic intrinsics": (orthographic_intrinsics_camera,
                                       orthographic_intrinsics_rays)}


def reference(scene: Scene, rays) -> dict[str, np.ndarray]:
    """What the ray caster sees: object, face, depth, point and the normal Phong shades."""
    meshes = [obj.mesh for obj in scene.objects]
    counts = np.cumsum([0] + [len(m.vertices) for m in meshes])
    first_faces = np.cumsum([0] + [len(m.faces) for m in meshes])
    vertices = np.concatenate([m.vertices for m in meshes])
    faces = np.concatenate([m.faces + offset for m, offset in zip(meshes, counts)])
    hits = raycast(scene.camera, vertices, faces, rays)
    hit = hits.face >= 0
    obj = np.where(hit, np.searchsorted(first_faces, hits.face, side="right") - 1, -1)
    face = np.where(hit, hits.face - first_faces[np.maximum(obj, 0)], -1)
    right, up, forward = look_at_basis(np.asarray(scene.camera.eye),
                                       np.asarray(scene.camera.look))
    depth = np.where(hit, (hits.points - np.asarray(scene.camera.eye)) @ forward, np.inf)
    smooth = np.concatenate([vertex_normals(m) for m in meshes]).astype(np.float64)
    normal = normalise(np.sum(hits.weights[..., None] * smooth[faces[np.maximum(hits.face, 0)]],
                              axis=-2))
    flat = face_normals(vertices, faces)[np.maximum(hits.face, 0)]
    return {"object": obj, "face": face, "depth": depth, "position": hits.points,
            "normal": np.where(hit[..., None], normal, 0.0),
            "flat normal": np.where(hit[..., None], flat, 0.0), "hits": hits}


@pytest.mark.parametrize("camera_kind", list(CAMERAS))
def test_depth_normals_ids_and_positions_match_the_ray_caster(renderer, camera_kind):
    make_camera, make_rays = CAMERAS[camera_kind]
    scene = two_objects(make_camera())
    out = renderer.render(scene, outputs=ALL)
    expected = reference(scene, make_rays())
    assert set(out) == set(ALL)
    assert out["depth"].shape == (HEIGHT, WIDTH) and out["depth"].dtype == np.float32
    assert out["normal"].shape == out["position"].shape == (HEIGHT, WIDTH, 3)
    interior = same_within(expected["face"] * 2 + expected["object"]) & (expected["face"] >= 0)
    inside_objects = same_within(expected["object"]) & (expected["object"] >= 0)
    background = same_within(expected["object"]) & (expected["object"] < 0)
    assert interior.sum() > 800 and background.sum() > 1000
    # both objects in view, and their faces told apart
    assert set(np.unique(expected["object"][interior])) == {0, 1}
    np.testing.assert_array_equal(out["object"][interior], expected["object"][interior])
    np.testing.assert_array_equal(out["face"][interior], expected["face"][interior])
    size = 4.0  # the scene's extent
    for name, tolerance in (("depth", 1e-4 * size), ("position", 1e-4 * size),
                            ("normal", 1e-3)):
        difference = np.abs(out[name][inside_objects] - expected[name][inside_objects])
        assert difference.max() < tolerance, name
    assert np.allclose(np.linalg.norm(out["normal"][inside_objects], axis=-1), 1.0, atol=1e-5)
    assert np.all(np.isinf(out["depth"][background]))
    assert np.all(out["object"][background] == -1) and np.all(out["face"][background] == -1)
    assert np.all(out["normal"][background] == 0.0)
    assert np.all(np.isnan(out["position"][background]))


def test_every_mode_gives_the_same_depth_ids_and_points(renderer):
    scene = two_objects(fov_camera())
    phong = renderer.render(scene, outputs=ALL)
    for mode, interpolation in (("flat", "perspective"), ("gouraud", "perspective"),
                                ("gouraud", "scanline"), ("phong", "screen")):
        other = renderer.render(scene, outputs=ALL, mode=mode, interpolation=interpolation)
        for name in ("depth", "object", "face"):
            np.testing.assert_array_equal(other[name], phong[name], err_msg=f"{mode} {name}")
        np.testing.assert_array_equal(other["position"], phong["position"])
        assert not np.array_equal(other["colour"], phong["colour"])
    flat = renderer.render(scene, outputs=("normal",), mode="flat")
    expected = reference(scene, None)
    interior = same_within(expected["face"] * 2 + expected["object"]) & (expected["face"] >= 0)
    # constant shading's normal is the face's own, Phong's the interpolated one: on the sphere
    # they differ, on the box's flat faces they agree
    assert np.abs(flat["normal"] - expected["flat normal"])[interior].max() < 1e-3
    on_sphere = interior & (expected["object"] == 0)
    assert np.abs(flat["normal"] - phong["normal"])[on_sphere].max() > 0.05


def test_normals_are_turned_to_the_viewer_on_open_meshes(renderer):
    """A quad seen from behind: its normal, as shaded two-sided, points at the eye."""
    vertices = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]])
    quad = Mesh(vertices, np.array([[0, 1, 2], [0, 2, 3]]))
    scene = Scene(objects=[Object(quad)], lights=[Light.point((0, 0, 3))],
                  camera=Camera(eye=(0.2, 0.3, -3.0), look=(0, 0, 0), up=(0, 1, 0), width=64,
                                height=64))
    for mode in ("flat", "phong"):
        normal = renderer.render(scene, outputs=("normal", "object"), mode=mode)
        covered = same_within(normal["object"], 2) & (normal["object"] == 0)
        assert covered.sum() > 500
        np.testing.assert_allclose(normal["normal"][covered], np.tile([0.0, 0.0, -1.0],
                                                                       (covered.sum(), 1)),
                                   atol=1e-6)


def test_tiling_and_normalisation_leave_the_attributes_alone(renderer):
    scene = two_objects(fov_camera())
    whole = renderer.render(scene, outputs=ALL)
    tiled_renderer = Renderer(device=renderer.device, tile_side=40)
    assert len(tiled_renderer.tiles(WIDTH, HEIGHT, 16)) == 9
    faces = same_within(whole["face"] * 2 + whole["object"])
    for normalise_mode in ("saturate", "clamp", "max", "frame"):
        tiled = tiled_renderer.render(scene, outputs=ALL, normalise=normalise_mode)
        np.testing.assert_array_equal(tiled["object"], whole["object"])
        # a tile's own screen offsets round a pixel's weights differently: a few ulps of
        # depth, and a pixel on an edge between two faces may fall to the other
        np.testing.assert_array_equal(tiled["face"][faces], whole["face"][faces])
        assert (tiled["face"] != whole["face"]).sum() <= 3
        np.testing.assert_allclose(tiled["depth"], whole["depth"], rtol=1e-5)
        np.testing.assert_allclose(tiled["normal"], whole["normal"], atol=1e-4)
        if normalise_mode == "saturate":
            np.testing.assert_array_equal(tiled["colour"], whole["colour"])
        untiled = renderer.render(scene, outputs=ALL, normalise=normalise_mode)
        for name in ("depth", "object", "face", "normal"):
            np.testing.assert_array_equal(untiled[name], whole[name], err_msg=name)


def test_colour_stays_the_default_and_the_same(renderer):
    scene = two_objects(fov_camera())
    plain = renderer.render(scene)
    assert isinstance(plain, np.ndarray) and plain.shape == (HEIGHT, WIDTH, 4)
    with_outputs = renderer.render(scene, outputs=("depth", "colour"))
    assert list(with_outputs) == ["colour", "depth"]
    np.testing.assert_array_equal(with_outputs["colour"], plain)
    depth_only = renderer.render(scene, outputs=("depth",))
    assert list(depth_only) == ["depth"]
    np.testing.assert_array_equal(depth_only["depth"], with_outputs["depth"])
    frames = list(renderer.frames([scene, scene], outputs=("object",)))
    assert len(frames) == 2 and all(list(frame) == ["object"] for frame in frames)


def test_bad_outputs_are_refused(renderer):
    scene = two_objects(fov_camera())
    with pytest.raises(InputError, match="unknown output 'colours'"):
        renderer.render(scene, outputs=("colours",))
    with pytest.raises(InputError, match="wire frame"):
        renderer.render(scene, outputs=("depth",), mode="wireframe")
    assert renderer.render(scene, outputs=("colour",), mode="wireframe")["colour"].shape == \
        (HEIGHT, WIDTH, 4)


def test_intrinsics_equal_to_a_fov_camera_give_the_same_picture(renderer):
    fov = 42.0
    camera = fov_camera()
    focal = WIDTH / 2 / math.tan(math.radians(fov) / 2)
    vertical = camera.vertical_fov
    right, up, forward = look_at_basis(EYE, LOOK)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, up, -forward])
    pose[:3, 3] = EYE
    calibrated = Camera.from_intrinsics(
        focal, HEIGHT / 2 / math.tan(math.radians(vertical) / 2), (WIDTH - 1) / 2,
        (HEIGHT - 1) / 2, WIDTH, HEIGHT, pose, convention="opengl")
    np.testing.assert_allclose(calibrated.intrinsics, camera.intrinsics, rtol=1e-12)
    for mode in ("flat", "gouraud", "phong"):
        a = renderer.render(two_objects(camera, mode))
        b = renderer.render(two_objects(calibrated, mode))
        assert np.abs(a.astype(int) - b.astype(int)).max() <= 1, mode


def test_every_pose_convention_gives_the_same_camera():
    reference_camera = intrinsics_camera()
    for kind in ("camera_to_world", "world_to_camera"):
        for convention in ("opencv", "opengl"):
            camera = intrinsics_camera(kind, convention)
            for a, b in zip(camera.basis(), reference_camera.basis()):
                np.testing.assert_allclose(a, b, atol=1e-12)
            np.testing.assert_allclose(camera.eye, EYE, atol=1e-12)
            np.testing.assert_allclose(camera.intrinsics, [[150, 0, 57.3], [0, 140, 50.1],
                                                           [0, 0, 1]], rtol=1e-12)


def test_orthographic_intrinsics_project_as_the_affine_camera():
    """u = fx x + cx, v = fy y + cy in OpenCV's camera axes, whatever the pose's form."""
    fx, fy, cx, cy = ORTHOGRAPHIC_INTRINSICS
    right, up, _ = look_at_basis(EYE, LOOK)
    points = np.random.default_rng(3).normal(size=(50, 3)) * 2.0 + LOOK
    x, y = (points - EYE) @ right, (points - EYE) @ -up
    expected = np.stack([fx * x + cx, fy * y + cy], axis=1)
    for kind in ("camera_to_world", "world_to_camera"):
        for convention in ("opencv", "opengl"):
            camera = orthographic_intrinsics_camera(kind, convention)
            assert camera.orthographic and camera.view_height == pytest.approx(HEIGHT / fy)
            # project() puts a pixel's centre at +0.5, OpenCV at 0
            np.testing.assert_allclose(camera.project(points) - 0.5, expected, atol=1e-6)
    with pytest.raises(InputError, match="square"):
        Camera.from_intrinsics(28.0, 30.0, cx, cy, WIDTH, HEIGHT, np.eye(4),
                               projection="orthographic")
    with pytest.raises(InputError, match="projection"):
        Camera.from_intrinsics(28.0, 28.0, cx, cy, WIDTH, HEIGHT, np.eye(4),
                               projection="fisheye")


def test_bad_cameras_are_refused():
    pose = np.eye(4)
    with pytest.raises(InputError, match="rotation"):
        Camera.from_intrinsics(100, 100, 50, 50, 100, 100, np.diag([2.0, 2.0, 2.0, 1.0]))
    with pytest.raises(InputError, match="4x4"):
        Camera.from_intrinsics(100, 100, 50, 50, 100, 100, np.eye(3))
    with pytest.raises(InputError, match="focal"):
        Camera.from_intrinsics(-1, 100, 50, 50, 100, 100, pose)
    with pytest.raises(InputError, match="convention"):
        Camera.from_intrinsics(100, 100, 50, 50, 100, 100, pose, convention="directx")
    with pytest.raises(InputError, match="view height"):
        Camera(projection="orthographic", view_height=0.0)
    with pytest.raises(InputError, match="projection"):
        Camera(projection="fisheye")


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_orthographic_picture_matches_the_reference_with_the_viewer_at_infinity(renderer, mode):
    """With parallel rays and V constant the notes' "viewer at infinity" is exact."""
    scene = sphere_scene(size=96, mode=mode, viewer="infinite")
    eye, look = np.asarray(scene.camera.eye), np.asarray(scene.camera.look)
    scene.camera = Camera(eye=tuple(eye), look=tuple(look), width=96, height=96,
                          projection="orthographic", view_height=2.6)
    hits = raycast(scene.camera, scene.objects[0].mesh.vertices, scene.objects[0].mesh.faces,
                   orthographic_rays(eye, look, 96, 96, 2.6))
    image = renderer.render(scene)
    mask = hits.interior() if mode == "flat" else hits.smooth_interior()
    assert_matches(image, expected_pixels(scene, hits, mode), mask)
    # the sphere is a circle of the sphere's own radius: 1 unit = 96 / 2.6 pixels
    covered = (image[..., :3] > 0).any(axis=-1).sum()
    assert abs(covered - math.pi * (96 / 2.6) ** 2) < 0.03 * covered


def test_off_centre_principal_point_moves_the_picture(renderer):
    scene = two_objects(intrinsics_camera())
    moved = two_objects(Camera.from_intrinsics(150.0, 140.0, 57.3 + 10, 50.1 - 6, WIDTH,
                                               HEIGHT, _pose_of(scene.camera)))
    a = renderer.render(scene, outputs=("object",))["object"]
    b = renderer.render(moved, outputs=("object",))["object"]
    # the principal point is where the axis meets the picture: the view shifts with it
    np.testing.assert_array_equal(b[10:-10, 20:-20], a[16:-4, 10:-30])


def _pose_of(camera: Camera) -> np.ndarray:
    right, up, forward = camera.basis()
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, -up, forward])
    pose[:3, 3] = camera.eye
    return pose


# ----- the command line: --depth, --normals, --ids, --positions, --camera, --projection

SCENE_FILE = """
eyep 0.8 -5.5 2  lookp 0.6 0 0  up 0 0 1  fov 42 30  screen 120 96
light 1 point 2 -3 3 noshadow
surface plastic ambient .05 .08 .1 diffuse .6 .4 .3 specular .5 .6 .7 specpow 12
sphere plastic 1 0 0 0
box 1.2 0.3 -0.8 2.4 1.5 0.4
"""


@pytest.fixture(scope="module")
def scene_path(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("outputs") / "two.ray"
    path.write_text(SCENE_FILE)
    return str(path)


def _api_outputs(path: str, **camera_changes) -> dict[str, np.ndarray]:
    from dataclasses import replace

    from wgshade.formats.rayfile import load_scene

    scene = load_scene(path)
    if camera_changes:
        scene = replace(scene, camera=replace(scene.camera, **camera_changes))
    return Renderer().render(scene, outputs=ALL)


def test_cli_writes_each_array_and_they_read_back(scene_path, tmp_path):
    import imageio.v3 as iio
    from commands import run
    from PIL import Image

    from wgshade.formats.images import DEPTH_SCALE_KEY

    files = {name: str(tmp_path / name) for name in
             ("d.npy", "d.png", "n.npy", "n.png", "i.npy", "i.png", "p.npy", "c.png")}
    result = run("render", scene_path, "-o", files["c.png"], "--depth", files["d.npy"],
                 "--normals", files["n.npy"], "--ids", files["i.npy"], "--positions",
                 files["p.npy"])
    assert result.returncode == 0, result.stderr
    result = run("render", scene_path, "--depth", files["d.png"], "--depth-scale", "5000",
                 "--normals", files["n.png"], "--ids", files["i.png"])
    assert result.returncode == 0, result.stderr
    expected = _api_outputs(scene_path)
    np.testing.assert_array_equal(iio.imread(files["c.png"]), expected["colour"])
    np.testing.assert_array_equal(np.load(files["d.npy"]), expected["depth"])
    np.testing.assert_array_equal(np.load(files["n.npy"]), expected["normal"])
    np.testing.assert_array_equal(np.load(files["p.npy"]), expected["position"])
    ids = np.load(files["i.npy"])
    np.testing.assert_array_equal(ids[..., 0], expected["object"])
    np.testing.assert_array_equal(ids[..., 1], expected["face"])
    # the 16-bit PNG states its scale; levels / scale give the depth to half a level
    levels = iio.imread(files["d.png"])
    assert levels.dtype == np.uint16
    scale = float(Image.open(files["d.png"]).text[DEPTH_SCALE_KEY])
    assert scale == 5000.0
    drawn = np.isfinite(expected["depth"])
    np.testing.assert_array_equal(levels == 0, ~drawn)
    assert np.abs(levels[drawn] / scale - expected["depth"][drawn]).max() <= 0.5 / scale + 1e-6
    picture = iio.imread(files["n.png"]).astype(float)
    assert np.abs(picture[drawn] / 127.5 - 1.0 - expected["normal"][drawn]).max() <= 0.5 / 127.5
    np.testing.assert_array_equal(iio.imread(files["i.png"]).astype(int) - 1, expected["object"])


def test_cli_exr_round_trips_or_is_refused_before_rendering(scene_path, tmp_path):
    from commands import assert_one_line_error, run

    from wgshade.formats.images import check_array_path

    path = tmp_path / "d.exr"
    try:
        check_array_path(str(path), "depth")
    except InputError:
        assert_one_line_error(run("render", scene_path, "--depth", str(path)), 2, "EXR", ".npy")
        assert not path.exists()
        return
    import imageio.v3 as iio

    assert run("render", scene_path, "--depth", str(path)).returncode == 0
    np.testing.assert_array_equal(iio.imread(path), _api_outputs(scene_path)["depth"])


def test_cli_refuses_what_it_cannot_write(scene_path, tmp_path):
    from commands import assert_one_line_error, run

    assert_one_line_error(run("render", scene_path), 2, "nothing to write")
    assert_one_line_error(run("render", scene_path, "--mode", "wireframe", "--depth",
                              str(tmp_path / "d.npy")), 2, "wire frame")
    assert_one_line_error(run("render", scene_path, "--positions", str(tmp_path / "p.png")),
                          2, "p.png", ".npy")
    assert_one_line_error(run("render", scene_path, "-o", str(tmp_path / "x.png"),
                              "--view-height", "2"), 2, "--projection orthographic")
    # depths of 5.6 units do not fit 16 bits at 20000 levels a unit: refused, nothing written
    assert_one_line_error(run("render", scene_path, "-o", str(tmp_path / "c.png"), "--depth",
                              str(tmp_path / "d.png"), "--depth-scale", "20000"), 2,
                          "16-bit", "--depth-scale")
    assert not (tmp_path / "d.png").exists() and not (tmp_path / "c.png").exists()
    assert not any(tmp_path.iterdir())


def test_cli_camera_file_and_projections(scene_path, sphere_obj_path, tmp_path):
    import json

    import imageio.v3 as iio
    from commands import assert_one_line_error, run

    camera = intrinsics_camera("world_to_camera", "opengl")
    right, up, forward = camera.basis()
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, up, -forward])
    pose[:3, 3] = camera.eye
    description = {"width": WIDTH, "height": HEIGHT,
                   "K": [[150.0, 0, 57.3], [0, 140.0, 50.1], [0, 0, 1]],
                   "world_to_camera": np.linalg.inv(pose).tolist(), "convention": "opengl"}
    camera_file = tmp_path / "camera.json"
    camera_file.write_text(json.dumps(description))
    output = tmp_path / "calibrated.png"
    result = run("render", scene_path, "-o", str(output), "--camera", str(camera_file))
    assert result.returncode == 0, result.stderr
    from dataclasses import replace

    from wgshade.formats.rayfile import load_scene

    expected = Renderer().render(replace(load_scene(scene_path), camera=camera))
    np.testing.assert_array_equal(iio.imread(output), expected)
    camera_file.write_text('{"width": 120,\n "height": }')
    assert_one_line_error(run("render", scene_path, "-o", str(output), "--camera",
                              str(camera_file)), 2, "camera.json:2:")
    # a bare mesh, framed orthographically: the sphere's outline fills the picture's height
    ortho = tmp_path / "ortho.png"
    result = run("render", sphere_obj_path, "-o", str(ortho), "--projection", "orthographic",
                 "--size", "200x100")
    assert result.returncode == 0, result.stderr
    covered = (iio.imread(ortho)[..., :3] > 0).any(axis=-1)
    rows, columns = np.flatnonzero(covered.any(axis=1)), np.flatnonzero(covered.any(axis=0))
    height = rows[-1] - rows[0] + 1
    assert abs(height - 100 / 1.05) <= 2 and abs((columns[-1] - columns[0] + 1) - height) <= 2


@pytest.fixture(scope="module")
def sphere_obj_path(tmp_path_factory) -> str:
    path = tmp_path_factory.mktemp("mesh") / "sphere.obj"
    trimesh.creation.icosphere(subdivisions=3).export(str(path))
    return str(path)


def test_scene_files_choose_the_projection():
    from wgshade.formats.rayfile import parse_scene

    scene = parse_scene("eyep 0 -5 0 lookp 0 0 0 fov 40\nprojection orthographic 3\n"
                        "sphere 1 0 0 0")
    assert scene.camera.orthographic and scene.camera.view_height == 3.0
    scene = parse_scene("eyep 0 -5 0 lookp 0 0 0 fov 40\nprojection orthographic\n"
                        "sphere 1 0 0 0")
    # without a height: what the fov spans at the look point
    assert scene.camera.half_extent()[1] == pytest.approx(5 * math.tan(math.radians(20)))
    with pytest.raises(InputError, match=r"x.ray:2:25: the view height must be above 0"):
        parse_scene("sphere 1 0 0 0\nprojection orthographic 0", "x.ray")


@pytest.mark.parametrize("count", [3, 10])
def test_object_ids_of_many_objects_in_every_mode(renderer, count):
    """Deferred Phong carries faces in its surface for up to 8 objects, a second target beyond
    (as the other modes do): both give the ray caster's objects and faces."""
    objects = [Object(icosphere(1, radius=0.4, centre=(x, 0.0, 0.0)), PLASTIC)
               for x in np.linspace(-2.7, 2.7, count)]
    scene = Scene(objects=objects, lights=[Light.point((0.0, -4.0, 3.0))],
                  camera=Camera(eye=(0.0, -6.0, 1.0), look=(0.0, 0.0, 0.0), fov=60.0,
                                width=161, height=63))  # odd: no padding assumed
    expected = reference(scene, None)
    interior = same_within(expected["face"] * 16 + expected["object"]) & (expected["face"] >= 0)
    assert set(np.unique(expected["object"][interior])) == set(range(count))
    for mode in ("phong", "gouraud", "flat"):
        out = renderer.render(scene, outputs=("colour", "object", "face", "depth"), mode=mode)
        np.testing.assert_array_equal(out["object"][interior], expected["object"][interior])
        np.testing.assert_array_equal(out["face"][interior], expected["face"][interior])
        inside = same_within(expected["object"]) & (expected["object"] >= 0)
        assert np.abs(out["depth"][inside] - expected["depth"][inside]).max() < 1e-4 * 6


def test_cli_refuses_two_outputs_on_one_path_before_rendering(scene_path, tmp_path):
    from commands import assert_one_line_error, run

    same = str(tmp_path / "same.png")
    assert_one_line_error(run("render", scene_path, "--depth", same, "--ids", same), 2,
                          "same.png", "--depth", "--ids")
    # the same file however it is spelt, the picture among them
    (tmp_path / "sub").mkdir()
    spelt = str(tmp_path / "sub" / ".." / "same.png")
    assert_one_line_error(run("render", scene_path, "-o", same, "--depth", spelt), 2,
                          "same.png", "-o", "--depth")
    assert_one_line_error(run("render", scene_path, "--normals", same, "-o", same), 2,
                          "-o", "--normals")
    assert sorted(path.name for path in tmp_path.iterdir()) == ["sub"]
    assert not any((tmp_path / "sub").iterdir())


# ----- camera files: what they may hold, and what is refused

def _camera_description(**changes) -> dict:
    """The intrinsics camera as a camera file holds it; a change to None drops the key."""
    right, up, forward = look_at_basis(EYE, LOOK)
    pose = np.eye(4)
    pose[:3, :3] = np.column_stack([right, -up, forward])
    pose[:3, 3] = EYE
    fx, fy, cx, cy = INTRINSICS
    description = {"width": WIDTH, "height": HEIGHT, "fx": fx, "fy": fy, "cx": cx, "cy": cy,
                   "camera_to_world": pose.tolist()}
    description.update(changes)
    return {key: value for key, value in description.items() if value is not None}


def _load(tmp_path, **changes) -> Camera:
    import json

    from wgshade.formats.cameras import load_camera

    path = tmp_path / "camera.json"
    path.write_text(json.dumps(_camera_description(**changes)))
    return load_camera(str(path))


def _same_camera(a: Camera, b: Camera) -> None:
    assert (a.width, a.height, a.projection) == (b.width, b.height, b.projection)
    for u, v in zip(a.basis(), b.basis()):
        np.testing.assert_allclose(u, v, atol=1e-12)
    np.testing.assert_allclose(a.eye, b.eye, atol=1e-12)
    np.testing.assert_allclose(a.intrinsics, b.intrinsics, rtol=1e-12)


def test_a_camera_file_refuses_keys_it_does_not_know(tmp_path):
    with pytest.raises(InputError, match=r"camera.json: unknown key 'convension' \(did you "
                                         r"mean 'convention'\?\)"):
        _load(tmp_path, convension="opengl")
    with pytest.raises(InputError, match="'focal', key 'skew'"):
        _load(tmp_path, focal=150.0, skew=0.0)
    with pytest.raises(InputError, match="camera.json: unknown projection 'fisheye'"):
        _load(tmp_path, projection="fisheye")
    # a pinhole draws no lens distortion: zeros pass, anything else is refused
    _same_camera(_load(tmp_path, distortion=[0, 0, 0, 0, 0.0]), intrinsics_camera())
    with pytest.raises(InputError, match="distortion .* not drawn"):
        _load(tmp_path, distortion=[-0.2, 0.05, 0, 0, 0])
    with pytest.raises(InputError, match="distortion must be a list"):
        _load(tmp_path, distortion="none")


def test_a_camera_file_takes_whole_numbers_written_as_floats(tmp_path):
    camera = _load(tmp_path, width=float(WIDTH), height=float(HEIGHT))
    assert type(camera.width) is int and type(camera.height) is int
    _same_camera(camera, intrinsics_camera())
    with pytest.raises(InputError, match="camera.json: width must be a whole number, got "
                                         "120.5"):
        _load(tmp_path, width=120.5)
    with pytest.raises(InputError, match="height must be a finite number, got '96'"):
        _load(tmp_path, height="96")
    with pytest.raises(InputError, match="fx must be a finite number, got True"):
        _load(tmp_path, fx=True)


def test_a_camera_files_K_is_a_pinhole_or_refused(tmp_path):
    fx, fy, cx, cy = INTRINSICS
    K = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
    plain = {"fx": None, "fy": None, "cx": None, "cy": None}
    _same_camera(_load(tmp_path, K=K.tolist(), **plain), intrinsics_camera())
    # any multiple of K is the same camera (homogeneous coordinates): fx is 150, not 300
    scaled = _load(tmp_path, K=(2.0 * K).tolist(), **plain)
    np.testing.assert_allclose(scaled.intrinsics, K, rtol=1e-12)
    _same_camera(_load(tmp_path, K=(-0.5 * K).tolist(), **plain), intrinsics_camera())
    skewed = K.copy()
    skewed[0, 1] = 0.7
    with pytest.raises(InputError, match="camera.json: K has a skew"):
        _load(tmp_path, K=skewed.tolist(), **plain)
    mixed = K.copy()
    mixed[1, 0] = 2.0
    with pytest.raises(InputError, match=r"K\[1\]\[0\] must be 0"):
        _load(tmp_path, K=mixed.tolist(), **plain)
    for last in ((0.0, 0.001, 1.0), (0.2, 0.0, 1.0), (0.0, 0.0, 0.0)):
        row = K.copy()
        row[2] = last
        with pytest.raises(InputError, match="K's last row must be 0 0 1"):
            _load(tmp_path, K=row.tolist(), **plain)
    with pytest.raises(InputError, match="K and fx, cy both give the intrinsics"):
        _load(tmp_path, K=K.tolist(), fy=None, cx=None)
    with pytest.raises(InputError, match="K must be a 3x3 matrix"):
        _load(tmp_path, K=K[:2].tolist(), **plain)


def test_an_orthographic_camera_file_by_scale_or_view_height(tmp_path):
    fx, fy, cx, cy = ORTHOGRAPHIC_INTRINSICS
    expected = orthographic_intrinsics_camera()
    by_scale = _load(tmp_path, projection="orthographic", fx=fx, fy=fy, cx=cx, cy=cy)
    by_height = _load(tmp_path, projection="orthographic", fx=None, fy=None,
                      view_height=HEIGHT / fy, cx=cx, cy=cy)
    points = np.random.default_rng(5).normal(size=(40, 3)) + LOOK
    for camera in (by_scale, by_height):
        assert camera.orthographic and camera.view_height == pytest.approx(HEIGHT / fy)
        np.testing.assert_allclose(camera.project(points), expected.project(points), atol=1e-6)
    # without cx, cy the view is centred: the eye's line of sight through the middle
    centred = _load(tmp_path, projection="orthographic", fx=None, fy=None, cx=None, cy=None,
                    view_height=2.0)
    np.testing.assert_allclose(centred.project(np.array(EYE) + 3.0 * (LOOK - EYE)),
                               [[WIDTH / 2.0, HEIGHT / 2.0]], atol=1e-9)
    with pytest.raises(InputError, match="view_height is for an orthographic camera"):
        _load(tmp_path, view_height=2.0)
    with pytest.raises(InputError, match="view_height and fx, fy both give the scale"):
        _load(tmp_path, projection="orthographic", view_height=2.0)
    with pytest.raises(InputError, match="square"):
        _load(tmp_path, projection="orthographic", fx=28.0, fy=30.0)


def _render_args(*argv: str):
    from wgshade.inputs.flags import build_parser

    return build_parser().parse_args(["render", *argv])


def _write_camera(tmp_path, name: str, **changes) -> str:
    import json

    path = tmp_path / name
    path.write_text(json.dumps(_camera_description(**changes)))
    return str(path)


def test_cli_camera_file_made_orthographic_keeps_its_pose(scene_path, tmp_path):
    """--camera with --projection orthographic: the pose and principal point kept, the
    scale the file's fy gives at the depth of the scene's middle (or --view-height's)."""
    from wgshade.formats.rayfile import load_scene
    from wgshade.inputs.load import load_input

    camera_file = _write_camera(tmp_path, "camera.json")
    output = str(tmp_path / "x.png")
    points = np.concatenate([obj.mesh.vertices for obj in load_scene(scene_path).objects])
    right, up, forward = look_at_basis(EYE, LOOK)
    depth = ((points.min(axis=0) + points.max(axis=0)) / 2.0 - EYE) @ forward
    _, fy, cx, cy = INTRINSICS
    probes = np.random.default_rng(9).normal(size=(30, 3)) + LOOK
    x, y = (probes - EYE) @ right, (probes - EYE) @ -up
    for extra, scale in (((), fy / depth), (("--view-height", "2.5"), HEIGHT / 2.5)):
        camera = load_input(_render_args(scene_path, "-o", output, "--camera", camera_file,
                                         "--projection", "orthographic", *extra)).camera
        assert camera.orthographic
        np.testing.assert_allclose(camera.project(probes) - 0.5,
                                   np.stack([scale * x + cx, scale * y + cy], axis=1),
                                   atol=1e-6)


def test_cli_orthographic_camera_files_render_and_refuse_perspective(scene_path, tmp_path):
    import imageio.v3 as iio
    from commands import assert_one_line_error, run

    fx, fy, cx, cy = ORTHOGRAPHIC_INTRINSICS
    camera_file = _write_camera(tmp_path, "ortho.json", projection="orthographic", fx=fx,
                                fy=fy, cx=cx, cy=cy)
    output = tmp_path / "ortho.png"
    result = run("render", scene_path, "-o", str(output), "--camera", camera_file)
    assert result.returncode == 0 and result.stderr == "", result.stderr
    from dataclasses import replace

    from wgshade.formats.rayfile import load_scene

    expected = Renderer().render(replace(load_scene(scene_path),
                                         camera=orthographic_intrinsics_camera()))
    np.testing.assert_array_equal(iio.imread(output), expected)
    output.unlink()
    assert_one_line_error(run("render", scene_path, "-o", str(output), "--camera", camera_file,
                              "--projection", "perspective"), 2, "ortho.json", "orthographic")
    assert_one_line_error(run("render", scene_path, "-o", str(output), "--camera",
                              _write_camera(tmp_path, "c.json"), "--view-height", "2"), 2,
                          "--projection orthographic")
    assert_one_line_error(run("render", scene_path, "-o", str(output), "--camera",
                              _write_camera(tmp_path, "typo.json", convension="opengl")), 2,
                          "typo.json", "'convension'")
    assert not output.exists()


def test_cli_warns_when_a_camera_file_sees_nothing(scene_path, tmp_path):
    from commands import run

    output = str(tmp_path / "x.png")
    seeing = run("render", scene_path, "-o", output, "--camera",
                 _write_camera(tmp_path, "good.json"))
    assert seeing.returncode == 0 and seeing.stderr == "", seeing.stderr
    # the OpenCV pose read as OpenGL's: the camera looks away from the scene
    backwards = _write_camera(tmp_path, "backwards.json", convention="opengl")
    result = run("render", scene_path, "-o", output, "--camera", backwards)
    assert result.returncode == 0
    assert result.stderr.strip() == (f"wgshade: warning: {backwards}: the camera sees nothing "
                                     "of the scene (is its convention, opencv or opengl, or "
                                     "the pose's kind right?)")
    # turned a little off to one side, every vertex beyond the picture's left edge
    turn = trimesh.transformations.rotation_matrix(math.radians(-60), (0, 0, 1), EYE)
    pose = turn @ np.array(_camera_description()["camera_to_world"])
    aside = run("render", scene_path, "-o", output, "--camera",
                _write_camera(tmp_path, "aside.json", camera_to_world=pose.tolist()))
    assert "sees nothing" in aside.stderr
    assert "sees nothing" in run("render", scene_path, "-o", output, "--eye", "0,-20,0",
                                 "--look", "0,-30,0").stderr
