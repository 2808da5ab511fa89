"""Rayshade's solid textures on the device (wgsl/model/textures.wgsl, noise.wgsl) against their
numpy twins (wgshade/model/textures.py) evaluated at the points the numpy ray caster finds:
per pixel in Phong (deferred, and lit in the render pass) and the trace mode, per vertex in
Gouraud and per face in flat shading."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from reference import same_within

from scenes import _facing, hits_for, quad_mesh, quad_scene
from wgshade.geometry.mesh import face_normals
from wgshade.geometry.refine import subdivided
from wgshade.model.illumination import illuminate, to_pixels, view_vectors
from wgshade.model.textures import texture_points, textured
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.textures import Mapping, SolidTexture, TextureImage


def _space(scale: float, shift: float = 0.0) -> np.ndarray:
    """World to texture: scaled by `scale`, then moved by `shift` along every axis."""
    matrix = np.diag([scale, scale, scale, 1.0])
    matrix[:3, 3] = shift
    return matrix


_PIXELS = np.random.default_rng(5).integers(0, 256, (5, 6, 3)).astype(np.uint8)
IMAGE = TextureImage(_PIXELS, name="random")
IMAGE_ALPHA = TextureImage(_PIXELS, _PIXELS[..., 0], name="random alpha")
BLUE = Material(ambient=(0.0, 0.05, 0.1), diffuse=(0.1, 0.3, 0.8), specular=(0.2, 0.2, 0.2),
                specpow=5.0)
TEXTURES = {
    "checker": SolidTexture("checker", _space(2.5, 0.1), surface=BLUE),
    "marble": SolidTexture("marble", _space(1.5)),
    "wood": SolidTexture("wood", _space(1.5)),
    "fbm": SolidTexture("fbm", _space(3.0), (0.5, 1.0, 0.5, 2.0, 4, -0.3)),
    "fbm-map": SolidTexture("fbm", _space(3.0), (0.4, 1.0, 0.5, 2.0, 4, -0.3),
                            colormap=np.linspace(0, 1, 256)[:, None] * [1.0, 0.6, 0.2]),
    "bump": SolidTexture("bump", _space(3.0), (0.5,)),
    "fbmbump": SolidTexture("fbmbump", _space(3.0), (0.0, 0.4, 0.5, 2.0, 3)),
    # (a mesh's uv is its triangles'; planar mappings' in model space, turned by the texture's
    # own transform: uv and dpdu, dpdv)
    "stripe": SolidTexture("stripe", _space(2.5, 0.1), (0.1, 0.4), BLUE,
                           mapping=Mapping("planar", up=(0.2, 1.0, 0.0)),
                           own=np.array([[2.0, 1.0, 0, 0.1], [-1.0, 2.0, 0, 0.2], [0, 0, 2.5, 0],
                                         [0, 0, 0, 1]])),
    "blotch": SolidTexture("blotch", _space(3.0), (0.1,), surface=BLUE),
    "sky": SolidTexture("sky", _space(3.0), (0.8, 0.5, 2.0, 4, 0.6, 0.4)),
    "cloud": SolidTexture("cloud", _space(3.0), (0.5, 0.5, 2.0, 4, 0.4, 0.6, 0.4),
                          to_ray=_space(0.4)),
    "windy": SolidTexture("windy", _space(3.0), (0.5, 0.4, 1.0, 0.5, 3, 2.0, 0.5, 0.3)),
    "mount": SolidTexture("mount", _space(1.0, 0.4), (0.3, 0.2),
                          colormap=np.linspace(0, 1, 256)[:, None] * [0.4, 1.0, 0.7]),
    "gloss": SolidTexture("gloss", _space(1.0), (0.5,)),   # (one sample: its point is 0)
    # (component diffuse through a range, smooth; the colour component in place of a surface
    # of its own, by alpha, with tile -1 -1: the image all round one copy)
    "image": SolidTexture("image", _space(0.7, 0.3), (2, 1.5, 0.2, 1, 0, 0),
                          mapping=Mapping("planar"), image=IMAGE),
    "image-nearest": SolidTexture("image", _space(0.6, 0.5), (0, 1, 0, 0, -1, -1), BLUE,
                                  mapping=Mapping("planar"), image=IMAGE_ALPHA),
}


def textured_scene(*textures: SolidTexture, mesh: Mesh | None = None, size: int = 96) -> Scene:
    scene = quad_scene(size=size)
    material = replace(scene.objects[0].material, textures=textures)
    return replace(scene, objects=[Object(mesh or quad_mesh(), material)])


def expected_light(scene: Scene, points: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """The model with the material's textures applied at each point, by the numpy twins."""
    material = scene.objects[0].material
    surface = textured(material, points, normals,
                       origins=np.broadcast_to(scene.camera.eye, points.shape))
    views = view_vectors(points, scene.camera, scene.options.viewer)
    return illuminate(points, surface.normal, views, surface.at,  # type: ignore[arg-type]
                      scene.lights, scene.ambient)


def checker_cells(scene: Scene, points: np.ndarray) -> np.ndarray:
    """Each pixel's surface (0, or k for the k-th checker's) and, with an image texture not
    smooth, the image's pixel (planar: by the texture point's x and y), to keep off cells'
    edges."""
    material = scene.objects[0].material
    cells = textured(material, points, np.zeros(points.shape)).surface
    for texture in material.textures:
        if texture.kind == "image" and texture.value("smooth") == 0.0:
            height, width = texture.image.colours.shape[:2]
            uv = texture_points(texture, points)[..., :2] * [width, height]
            cells = cells + 1000 * (np.floor(uv[..., 0]) + 1000 * np.floor(uv[..., 1]))
    return cells


def assert_close(image: np.ndarray, expected: np.ndarray, mask: np.ndarray,
                 share: float = 0.0) -> None:
    """Within a level, but for `share` of the pixels (within 3 levels: noise's 32 bits)."""
    assert mask.sum() > 500
    difference = np.abs(image[..., :3].astype(int) - expected.astype(int)).max(axis=-1)[mask]
    assert (difference > 1).mean() <= share, f"{(difference > 1).sum()} of {mask.sum()}"
    assert difference.max() <= (1 if share == 0.0 else 3), difference.max()


@pytest.mark.parametrize("name", sorted(TEXTURES))
@pytest.mark.parametrize("mode", ["phong", "trace"])
def test_a_texture_per_pixel(renderer, name, mode):
    scene = textured_scene(TEXTURES[name])
    hits = hits_for(scene)
    mesh = scene.objects[0].mesh
    normals = _facing(np.broadcast_to(mesh.normals[0], hits.points.shape), hits, scene,
                      mesh.faces)
    expected = to_pixels(expected_light(scene, hits.points, normals), 1.0)
    mask = hits.interior() & same_within(checker_cells(scene, hits.points))
    image = renderer.render(scene, mode=mode)
    exact = ("checker", "stripe", "image-nearest")
    assert_close(image, expected, mask, share=0.0 if name in exact else 0.005)


def test_phong_lit_in_the_render_pass_draws_them_alike(renderer):
    """Vertex colours (white) make Phong light each fragment in the render pass."""
    scene = textured_scene(TEXTURES["checker"], TEXTURES["marble"])
    coloured = replace(quad_mesh(), colours=np.ones((4, 3)))
    forward = replace(scene, objects=[replace(scene.objects[0], mesh=coloured)])
    hits = hits_for(scene)
    mask = hits.interior() & same_within(checker_cells(scene, hits.points))
    deferred = renderer.render(scene)[..., :3].astype(int)
    assert_close(renderer.render(forward), deferred, mask, share=0.005)
    untextured = renderer.render(replace(scene, objects=[Object(quad_mesh(), BLUE)]))
    assert np.abs(deferred - untextured[..., :3])[mask].max() > 40


def test_stripe_per_vertex_and_per_face(renderer):
    test_checker_and_marble_per_vertex_and_per_face(renderer, ("stripe",))


def test_image_per_vertex_and_per_face(renderer):
    test_checker_and_marble_per_vertex_and_per_face(renderer, ("image",))


def test_checker_and_marble_per_vertex_and_per_face(renderer, textures=("checker", "marble")):
    """Gouraud: the model (textures and all) at each vertex, interpolated; flat: at each
    face's centroid with its normal."""
    mesh = subdivided(quad_mesh(), 6)
    scene = textured_scene(*(TEXTURES[name] for name in textures), mesh=mesh)
    hits = hits_for(scene)
    face = np.maximum(hits.face, 0)
    vertices, faces = mesh.vertices, mesh.faces
    normals = np.broadcast_to([0.0, 0.0, 1.0], vertices.shape)
    at_vertices = expected_light(scene, vertices, normals)   # the eye is above the quad
    gouraud = np.sum(hits.weights[..., None] * at_vertices[faces[face]], axis=-2)
    centroids = vertices[faces].mean(axis=1)
    flat = expected_light(scene, centroids, face_normals(vertices, faces))[face]
    mask = hits.interior()
    for mode, expected in (("gouraud", gouraud), ("flat", flat)):
        assert_close(renderer.render(scene, mode=mode), to_pixels(expected, 1.0), mask)


@pytest.mark.parametrize("uvs", [None, np.array([[0.1, 0.2], [0.9, 0.1], [0.8, 0.9], [0.2, 0.7]])])
def test_map_uv_on_a_meshs_triangles_in_the_trace_mode(renderer, uvs):
    """TriangleUV at each hit: the corners' uvs blended, or without them Rayshade's rule from
    the barycentrics; the raster modes say they give (0, 0)."""
    from wgshade.model.mappings import triangle_uv
    from wgshade.scene.errors import SceneWarning

    texture = SolidTexture("image", np.eye(4), (0, 1, 0, 0, 0, 0), mapping=Mapping("uv"),
                           image=IMAGE)
    mesh = replace(quad_mesh(), uvs=uvs)
    scene = textured_scene(texture, mesh=mesh)
    hits = hits_for(scene)
    face = np.maximum(hits.face, 0)
    corners = None if uvs is None else uvs[mesh.faces[face]]
    # (missed pixels: the first corner's weight)
    weights = np.where(hits.face[..., None] >= 0, hits.weights, [1.0, 0.0, 0.0])
    triangle = triangle_uv(weights, corners)
    normals = _facing(np.broadcast_to(mesh.normals[0], hits.points.shape), hits, scene,
                      mesh.faces)
    material = scene.objects[0].material
    surface = textured(material, hits.points, normals, triangle=triangle,
                       origins=np.broadcast_to(scene.camera.eye, hits.points.shape))
    views = view_vectors(hits.points, scene.camera, scene.options.viewer)
    expected = to_pixels(illuminate(hits.points, surface.normal, views, surface.at,
                                    scene.lights, scene.ambient), 1.0)
    height, width = IMAGE.colours.shape[:2]
    cells = np.floor(triangle[0] * width) + 1000 * np.floor(triangle[1] * height)
    mask = hits.interior() & same_within(cells)
    assert_close(renderer.render(scene, mode="trace"), expected, mask)
    with pytest.warns(SceneWarning, match="trace mode only"):
        renderer.render(scene, mode="phong")
