"""How each mode draws what the notes' pictures show: polygons as faces, full-width wire-frame
edges, nothing in front of the eye clipped away, inner walls seen from inside, normals trusted
over winding, screen-space weights unchanged by clipping and tiling, bounded pipeline caches."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import numpy as np
import pytest
from paths import SCENES
from reference import raycast

from scenes import PLASTIC, assert_matches, expected_pixels, hits_for, quad_scene
from wgshade.formats.rayfile import parse_scene
from wgshade.geometry.mesh import polygon_shading
from wgshade.geometry.primitives import box, icosphere, polygon
from wgshade.gpu import pipelines
from wgshade.model.illumination import illuminate, to_pixels, view_vectors
from wgshade.renderer import Renderer
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.options import RenderOptions


def _segment_distances(pixels: np.ndarray, segments: np.ndarray) -> np.ndarray:
    """Distance of each pixel centre (N, 2) to each segment (E, 2, 2): (N, E)."""
    a, b = segments[None, :, 0], segments[None, :, 1]
    span = b - a
    t = np.clip(np.sum((pixels[:, None] - a) * span, axis=-1)
                / np.maximum(np.sum(span * span, axis=-1), 1e-30), 0.0, 1.0)
    return np.linalg.norm(pixels[:, None] - (a + t[..., None] * span), axis=-1)


def _pixel_centres(camera: Camera) -> np.ndarray:
    x, y = np.meshgrid(np.arange(camera.width) + 0.5, np.arange(camera.height) + 0.5)
    return np.stack([x.ravel(), y.ravel()], axis=1)


@pytest.mark.parametrize("all_edges", [False, True])
@pytest.mark.parametrize("size", [100, 101])
def test_a_polygons_outline_is_drawn_at_the_full_width_and_no_diagonal(renderer, size,
                                                                       all_edges):
    corners = np.array([[-1.0, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]])
    camera = Camera(eye=(0, -5, 0), look=(0, 0, 0), up=(0, 0, 1), fov=40, width=size,
                    height=size)
    options = RenderOptions(mode="wireframe", all_edges=all_edges)
    image = renderer.render(Scene([Object(polygon(corners))], camera=camera, options=options))
    projected = camera.project(corners)
    outline = np.stack([projected, np.roll(projected, -1, axis=0)], axis=1)
    distance = _segment_distances(_pixel_centres(camera), outline).min(axis=1)
    lit = image[..., :3].reshape(-1, 3).min(axis=1) == 255
    half = options.line_width / 2
    assert lit[distance < half - 0.05].all(), "every outline pixel is drawn"
    assert not lit[distance > half + 0.05].any(), "nothing else: no diagonal"
    assert (distance < half - 0.05).sum() > 150


def test_hidden_edges_of_a_box_are_removed_and_silhouettes_kept(renderer):
    camera = Camera(eye=(3, -4, 2.5), look=(0, 0, 0), up=(0, 0, 1), fov=40, width=160,
                    height=160)
    image = renderer.render(Scene([Object(box(np.array([-1.0, -1, -1]), np.ones(3)))],
                                  camera=camera, options=RenderOptions(mode="wireframe")))
    cube = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    edges = [(i, j) for i in range(8) for j in range(i + 1, 8)
             if np.sum(cube[i] != cube[j]) == 1]
    hidden_corner = int(np.argmin(cube @ np.array([3, -4, 2.5])))  # the corner facing away
    visible = [e for e in edges if hidden_corner not in e]
    hidden = [e for e in edges if hidden_corner in e]
    projected = camera.project(cube)
    pixels = _pixel_centres(camera)
    to_visible = _segment_distances(pixels, projected[np.array(visible)]).min(axis=1)
    lit = image[..., :3].reshape(-1, 3).min(axis=1) == 255
    assert lit[to_visible < 0.7].all()
    # Hidden edges: away from every visible edge, nothing is drawn. (Beside the silhouette's
    # corners, where a hidden edge leaves the outline, its band may show a pixel outside it.)
    to_hidden = _segment_distances(pixels, projected[np.array(hidden)]).min(axis=1)
    to_corner = np.linalg.norm(pixels[:, None] - projected[None], axis=-1).min(axis=1)
    away = (to_hidden < 0.5) & (to_visible > 1.5) & (to_corner > 2.5)
    assert away.sum() > 50
    assert not lit[away].any()


def test_a_box_face_is_one_flat_shade_lit_at_its_centre(renderer):
    mesh = box(np.array([-1.0, -1, -1]), np.ones(3))
    scene = Scene([Object(mesh, PLASTIC)], lights=[Light.point((2.5, -3.0, 4.0))],
                  camera=Camera(eye=(3, -4, 2.5), look=(0, 0, 0), up=(0, 0, 1), fov=40,
                                width=128, height=128), options=RenderOptions(mode="flat"))
    image = renderer.render(scene)
    hits = raycast(scene.camera, mesh.vertices, mesh.faces)
    centroid, normal = polygon_shading(mesh)
    assert np.allclose(np.abs(normal).max(axis=1), 1.0)  # the box's own face normals
    views = view_vectors(centroid, scene.camera)
    per_face = to_pixels(illuminate(centroid, normal, views, PLASTIC, scene.lights,
                                    scene.ambient))
    face_polygon = np.where(hits.face >= 0, mesh.face_polygon[np.maximum(hits.face, 0)], -1)
    padded = np.pad(face_polygon, 1, constant_values=-2)
    interior = face_polygon >= 0
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            interior &= padded[1 + dy:1 + dy + 128, 1 + dx:1 + dx + 128] == face_polygon
    assert_matches(image, per_face[np.maximum(hits.face, 0)], interior)
    for side in np.unique(face_polygon[interior]):
        assert len(np.unique(image[interior & (face_polygon == side)][:, :3], axis=0)) == 1


def _sphere_at(centre: tuple[float, float, float], radius: float = 1.0) -> Object:
    return Object(icosphere(3, radius, centre), PLASTIC)


def test_a_near_object_is_not_clipped_by_a_far_one(renderer):
    camera = Camera(eye=(0, -5, 0), look=(0, 0, 0), width=96, height=96)
    lights = [Light.point((3, -5, 4))]
    alone = renderer.render(Scene([_sphere_at((0, 0, 0))], lights, camera))
    with_far = renderer.render(Scene([_sphere_at((0, 0, 0)), _sphere_at((1e6, 1e6, 0))],
                                     lights, camera))
    covered = alone[..., :3].max(axis=-1) > 0
    assert covered.sum() > 1000
    assert np.abs(alone.astype(int) - with_far.astype(int)).max() <= 1


def test_the_reviews_near_sphere_and_far_sphere_scene_shows_both(renderer):
    scene = parse_scene("eyep 0 -1.6 0.3 lookp 0 0 0 up 0 0 1 fov 60 screen 120 120\n"
                        "sphere 0.5 0 0 0\nsphere 1 60 80 0\nplane 0 0 -1 0 0 1\n")
    near_only = parse_scene("eyep 0 -1.6 0.3 lookp 0 0 0 up 0 0 1 fov 60 screen 120 120\n"
                            "sphere 0.5 0 0 0\n")
    image = renderer.render(scene, mode="gouraud")
    sphere = renderer.render(near_only, mode="gouraud")
    on_sphere = sphere[..., :3].max(axis=-1) > 0
    assert on_sphere.sum() > 2000
    assert np.abs(image.astype(int) - sphere.astype(int))[on_sphere].max() <= 1


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_the_eye_inside_a_closed_mesh_sees_its_inner_walls_lit(renderer, mode):
    wall = icosphere(2, 4.0)
    scene = Scene([Object(wall, PLASTIC)], lights=[Light.point((0.5, -1.0, 0.8))],
                  camera=Camera(eye=(0.3, 0.2, -0.1), look=(0, 3, 0), fov=70, width=64,
                                height=64), options=RenderOptions(mode=mode))
    image = renderer.render(scene)
    hits = hits_for(scene)
    assert (hits.face >= 0).all()
    mask = hits.interior(1) if mode == "flat" else hits.smooth_interior(1)
    assert_matches(image, expected_pixels(scene, hits, mode), mask)


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong"])
def test_vertex_normals_decide_a_faces_front_not_its_winding(renderer, mode):
    # Clockwise from the eye, normals towards it: Rayshade lights the side the normals face.
    scene = parse_scene("eyep 0 -5 0 lookp 0 0 0 up 0 0 1 fov 40 screen 64 64\n"
                        "surface s ambient .05 .05 .05 diffuse .8 .8 .8\nlight 1 point 1 -4 1\n"
                        "triangle s -1 0 -1 0 -1 0  0 0 1 0 -1 0  1 0 -1 0 -1 0\n")
    image = renderer.render(scene, mode=mode)
    hits = hits_for(scene)
    mesh = scene.objects[0].mesh
    def model(points: np.ndarray) -> np.ndarray:
        towards_eye = np.broadcast_to([0.0, -1.0, 0.0], points.shape)
        return illuminate(points, towards_eye, view_vectors(points, scene.camera),
                          scene.objects[0].material, scene.lights, scene.ambient)

    if mode == "flat":
        intensity = model(np.broadcast_to(mesh.vertices.mean(axis=0), hits.points.shape))
    elif mode == "gouraud":
        intensity = np.einsum("hwk,kc->hwc", hits.weights, model(mesh.vertices[mesh.faces[0]]))
    else:
        intensity = model(hits.points)
    expected = to_pixels(intensity)
    mask = hits.interior(1)
    assert_matches(image, expected, mask)
    assert image[mask][:, 0].min() > 150  # lit, not the ambient 13


def _screen_quad(fov: float) -> Scene:
    scene = quad_scene(interpolation="screen", lights=[Light.point((-0.9, -0.9, 0.3))],
                       size=80)
    scene.camera = Camera(eye=scene.camera.eye, look=scene.camera.look, fov=fov, width=80,
                          height=80)
    mesh = scene.objects[0].mesh
    mesh.normals = np.array([[0.3, 0.2, 1.0], [-0.4, 0.3, 1.0], [0.2, -0.5, 1.0],
                             [0.0, 0.4, 1.0]], np.float32)
    mesh.normals /= np.linalg.norm(mesh.normals, axis=1, keepdims=True)
    return scene


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
@pytest.mark.parametrize("fov, tile_side", [(25, 4096), (15, 4096), (55, 32)])
def test_screen_space_interpolation_survives_clipping_and_tiles(mode, fov, tile_side):
    scene = _screen_quad(fov)
    scene.options = RenderOptions(mode=mode, interpolation="screen")
    image = Renderer(tile_side=tile_side).render(scene)
    hits = hits_for(scene)
    assert_matches(image, expected_pixels(scene, hits, mode), hits.smooth_interior())


def test_a_polygon_reaching_behind_the_eye_is_drawn_perspective_correct(renderer):
    # No screen-space projection exists for it: it is interpolated as with perspective.
    scene = quad_scene(mode="gouraud", size=64)
    mesh = Mesh(np.array([[-3.0, -6, 0], [3, -6, 0], [3, 4, 0], [-3, 4, 0]]),
                np.array([[0, 1, 2], [0, 2, 3]]))
    scene.objects = [Object(mesh, PLASTIC)]
    perspective = renderer.render(scene)
    screen = renderer.render(scene, interpolation="screen")
    assert (perspective[..., :3].max(axis=-1) > 0).sum() > 1000
    assert np.abs(perspective.astype(int) - screen.astype(int)).max() <= 1


def test_every_mode_draws_with_every_interpolation(renderer):
    scene = parse_scene(open(os.path.join(SCENES, "orientation.ray")).read(),
                        os.path.join(SCENES, "orientation.ray"))
    for mode in ("wireframe", "flat", "gouraud", "phong"):
        pictures = [renderer.render(scene, mode=mode, interpolation=interpolation)
                    for interpolation in ("perspective", "screen", "scanline")]
        assert (pictures[0][..., :3].max(axis=-1) > 0).sum() > 500
        if mode in ("wireframe", "flat"):  # they interpolate nothing
            assert all(np.array_equal(pictures[0], other) for other in pictures[1:])


def test_compare_draws_every_panel_of_a_scan_line_scene(tmp_path):
    result = subprocess.run([sys.executable, "-m", "wgshade", "compare",
                             os.path.join(SCENES, "orientation.ray"), "-o",
                             str(tmp_path / "modes.png")], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "modes.png").exists()


def _resident_mib() -> float:
    with open("/proc/self/statm") as stream:
        return int(stream.read().split()[1]) * resource.getpagesize() / 2 ** 20


def test_a_renderer_of_many_different_scenes_stays_flat_in_memory():
    renderer = Renderer()
    camera = Camera(eye=(0, -4, 0), width=32, height=32)
    mesh = icosphere(1)

    def scene(variant: int) -> Scene:
        # A different sequence of light kinds, and a different count of objects, each time.
        lights = [Light.point((1, -3, 1)) if (variant >> bit) & 1 else
                  Light.directional((0, -1, 1)) for bit in range(8)]
        objects = [Object(mesh, Material(diffuse=(0.5, 0.2 * (k % 4), 0.3)))
                   for k in range(1 + variant % 12)]
        return Scene(objects, lights, camera)

    for variant in range(60):
        for mode in ("gouraud", "phong"):
            renderer.render(scene(variant), mode=mode)
    before = _resident_mib()
    for variant in range(60, 200):
        for mode in ("gouraud", "phong"):
            renderer.render(scene(variant), mode=mode)
    grown = _resident_mib() - before
    assert len(renderer.pipelines._render) <= pipelines.RENDER_PIPELINES_KEPT
    assert len(renderer.pipelines._output) <= pipelines.OUTPUT_PIPELINES_KEPT
    assert grown < 40, f"grew by {grown:.0f} MiB over 280 more scenes"


@pytest.mark.parametrize("mode", ["gouraud", "flat", "wireframe"])
def test_saturated_pictures_drawn_in_the_render_pass_match_the_output_pass(renderer, mode):
    """Saturated, gamma 1, the modes drawn in the render pass draw the picture's own 8-bit
    target (no output pass): the same pixels as through the linear colour target and the
    output pass (which a gamma a hair from 1 takes), within the colour target's 16-bit
    rounding; the background encoded as the output pass encodes it; rows of any width."""
    from dataclasses import replace

    scene = parse_scene(open(os.path.join(SCENES, "four_modes.ray")).read())
    scene = replace(scene, background=(0.2, 0.45, 0.65))   # (no channel at a half level)
    for size in ((97, 61), (128, 96)):
        picture = renderer.render(scene, mode=mode, size=size)
        through_output_pass = renderer.render(scene, mode=mode, size=size, gamma=1.0000001)
        assert picture.shape == (size[1], size[0], 4) and picture.flags["C_CONTIGUOUS"]
        difference = np.abs(picture.astype(int) - through_output_pass.astype(int))
        # (rounding, not truncation: that would move half the values)
        assert difference.max() <= 1 and (difference > 0).mean() < 0.25
        background = np.all(through_output_pass == through_output_pass[0, 0], axis=-1)
        assert background.mean() > 0.3
        np.testing.assert_array_equal(picture[0, 0, :3], to_pixels(np.array(scene.background)))
        np.testing.assert_array_equal(picture[background], through_output_pass[background])
