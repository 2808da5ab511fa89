"""The trace mode meets Rayshade's primitives exactly (wgsl/trace/shapes.wgsl): rays against
numpy's double-precision crossings of each canonical shape (tests/shapes_reference.py), the
silhouette of an exact sphere, Rayshade's own pictures of scenes written as its documentation
writes them, a numpy ray tracer of the same shapes, and pictures that do not change with the
scene's scale."""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest
from reference import traced_like_rayshade
from shapes_reference import shape_distances, shape_normals
from traced import offset_rule

from wgshade.formats.rayfile import parse_scene
from wgshade.formats.rayshade.language import Tessellation
from wgshade.model.illumination import illuminate, to_pixels, view_vectors
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Object, Scene

PRIMITIVES = {
    "sphere": "sphere 1.2 0.3 -0.2 0.5",
    "ellipsoid": "sphere 1 0 0 0 scale 1.5 0.7 1 rotate 1 1 0 35 translate 0.2 0 0.4",
    "box": "box -1 -0.5 -0.8  1.2 0.7 0.6 rotate 0 1 1 25",
    "disc": "disc 1.3 0.1 0.2 0.3  0.3 -0.4 1",
    "cylinder": "cylinder 0.7 -0.3 -1 -0.6  0.4 0.9 1.1",
    "cone": "cone 0.9 0 0 -1  0.2 0.3 0.2 1.2",
    "pointed cone": "cone 0 0.5 0.2 1.3  1 -0.2 0 -0.8",
    "torus": "torus 1.1 0.35 0.1 0 0.2  0.4 0.3 1",
    "flat torus": "torus 1 0.3 0 0 0  0 0 1 scale 1 1 0.5",
    "plane": "plane 0.2 0.1 -0.3  0.2 -0.5 1",
    "poly": "poly 1 0 0  0 1.2 0.3  -1 0.2 0.6  -0.3 -1 0 rotate 1 0 0 30",
    "concave poly": "poly -1 -1 0  1 -1 0  1 1 0  0.2 1 0  0.2 -0.2 0  -1 -0.2 0",
    "non-planar poly": "poly -1 -1 0  1 -1 0.2  1 1 0.9  -1 1 0.1",
}


def _scene(statement: str, extra: str = "", subdivisions: int = 4) -> Scene:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return parse_scene(f"eyep 0 -8 3  lookp 0 0 0  screen 64 48\n{statement}\n{extra}",
                           "shapes.ray", tessellation=Tessellation(subdivisions))


@pytest.mark.parametrize("name", PRIMITIVES)
def test_rays_meet_each_primitive_where_numpy_does(renderer, name):
    """2000 rays from all round (and from inside), towards points near the shape: each meets
    it, or not, where numpy's crossing of the canonical shape in double precision says, at
    its distance within the rounding of 32-bit coordinates; the tessellation the raster
    modes draw would be off by up to its sag, far more (an 8-segment sphere's 8%)."""
    scene = _scene(PRIMITIVES[name])
    shape = scene.objects[0].mesh.shape
    assert shape is not None and shape.kind in name.replace("ellipsoid", "sphere")
    rng = np.random.default_rng(len(name))
    count = 2000
    origins = rng.normal(size=(count, 3))
    origins *= rng.choice([0.2, 5.0], count)[:, None] / np.linalg.norm(origins, axis=-1,
                                                                        keepdims=True)
    targets = rng.uniform(-1.6, 1.6, size=(count, 3))
    directions = targets - origins
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    expected = shape_distances(shape, origins, directions)
    cast = renderer.cast_rays(scene, origins, directions)
    both = np.isfinite(expected) & cast.hit
    assert 200 < np.isfinite(expected).sum() and (cast.hit != np.isfinite(expected)).sum() <= 2
    error = np.abs(cast.distance[both] - expected[both])
    assert np.all(error <= 1e-4 * (1.0 + expected[both])), (name, error.max())
    assert np.all(cast.object[cast.hit] == 0)


def test_an_exact_spheres_silhouette_is_the_spheres_own(renderer):
    """A sphere of an icosahedron subdivided twice (320 faces): the raster modes draw its
    tessellation, inside the sphere's rim; the trace mode's pixels are the sphere's, pixel
    for pixel where the pixel's ray clears the rim by more than rounding."""
    scene = _scene("sphere 1.5 0 0 0\nbackground 0 0 1", "light 1 directional 0 -1 1", 2)
    scene = replace(scene, objects=[Object(scene.objects[0].mesh,
                                           Material(diffuse=(1.0, 0.0, 0.0),
                                                    specular=(0.0, 0.0, 0.0)))],
                    camera=scene.camera.with_size(96, 96))
    origin, directions = scene.camera.pixel_rays()
    shape = scene.objects[0].mesh.shape
    rays = directions.reshape(-1, 3)
    expected = np.isfinite(shape_distances(shape, np.broadcast_to(origin, rays.shape), rays))
    # how far each pixel's ray passes from the centre, against the radius
    closest = np.linalg.norm(np.cross(rays, -np.asarray(origin)), axis=-1) / 1.5
    clear = np.abs(closest - 1.0) > 1e-5
    traced = renderer.render(scene, mode="trace")[..., :3].reshape(-1, 3)
    covered = traced[:, 2] < 128
    assert np.array_equal(covered[clear], expected[clear]), (covered != expected).sum()
    raster = renderer.render(scene, mode="phong")[..., :3].reshape(-1, 3)[:, 2] < 128
    assert (raster != expected).sum() > 20   # the tessellation's rim falls short


@pytest.mark.parametrize("name", ["primitives", "glassy", "mirrors", "nonplanar", "nested",
                                  "heightfield"])
def test_the_trace_mode_draws_rayshades_primitives_as_rayshade_does(renderer, name):
    """tests/rayshade/NAME.png are Rayshade 4.0's pictures (ray -S 1 -j) of scenes written as
    its documentation writes them: primitives.ray a sphere, an ellipsoid, an open cylinder
    and cone and a disc on a plane under two lights; glassy.ray a glass sphere and a glass box
    standing on the plane (their transparent shadows, the box's floor face in the plane) and
    two tori seen through them, a rotated mirror box; mirrors.ray two mirrors facing each
    other, a surface and a light that cast no shadow; nonplanar.ray a poly whose fourth
    corner is off the plane of the first three, which Rayshade draws in its Newell plane
    (9% of the pixels were off where it was fanned into triangles as written); nested.ray a
    glass sphere inside another, whose media nest as Rayshade's stack (6.4% of the pixels
    were off where a ray leaving the inner one was taken to be in air); heightfield.ray a
    17 x 17 height field (hf.c's cells of two flat triangles, one height unset: its cells
    left out) scaled and turned, which was skipped. Within a level but at a few pixels of
    silhouettes and shadow edges, where one sample a pixel falls either side of the edge
    (with tessellated primitives 254 and 738 of primitives.ray's and glassy.ray's 43,200
    pixels were more than a level off, 8, 56 and 4 now)."""
    traced, rayshade = traced_like_rayshade(renderer, name)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert (np.percentile(off, 99) <= 1 and (off > 1).mean() <= 0.002
            and (off > 8).mean() <= 0.001), (name, (off > 1).sum(), (off > 8).sum())


LIT = Material(ambient=(0.1, 0.1, 0.1), diffuse=(0.7, 0.6, 0.5), specular=(0.4, 0.4, 0.4),
               specpow=25.0)


def test_the_trace_mode_matches_a_numpy_ray_tracer_of_the_exact_shapes(renderer):
    """A sphere, a cylinder, a torus and a box on a plane under a point light, by numpy: each
    pixel's ray from the eye meets the nearest shape (shapes_reference), lit by the one model
    with the shape's own normal, the light seen where a shadow ray from the point (offset as
    the renderer offsets it) meets no shape. The trace mode's pixels agree within a level,
    away from silhouettes and shadow edges."""
    scene = _scene("sphere 0.8 -1 0 0.8\ncylinder 0.4 1.2 0.5 0  1.2 0.5 1.5\n"
                   "torus 0.6 0.2 0.3 -1.4 0.2  0 0 1\nbox 0.4 0.8 0  1.0 1.6 0.4\n"
                   "plane 0 0 0  0 0 1", "light 1 point 3 -2 5")
    light = Light.point((3.0, -2.0, 5.0), (1.0, 1.0, 1.0))
    scene = replace(scene, objects=[replace(obj, material=LIT) for obj in scene.objects],
                    lights=[light], camera=scene.camera.with_size(120, 90))
    shapes = [obj.mesh.shape for obj in scene.objects]
    origin, directions = scene.camera.pixel_rays()
    rays = directions.reshape(-1, 3)
    starts = np.broadcast_to(np.asarray(origin, float), rays.shape)
    distances = np.stack([shape_distances(shape, starts, rays) for shape in shapes])
    nearest, owner = distances.min(axis=0), distances.argmin(axis=0)
    hit = np.isfinite(nearest)
    points = starts[hit] + rays[hit] * nearest[hit, None]
    normals = np.zeros_like(points)
    for index, shape in enumerate(shapes):
        mine = owner[hit] == index
        normals[mine] = shape_normals(shape, points[mine])
    normals *= np.where(np.sum(normals * rays[hit], -1) > 0, -1.0, 1.0)[:, None]
    offset_at = offset_rule(np.concatenate([obj.mesh.vertices for obj in scene.objects]),
                            scene.camera.eye)
    towards = np.asarray(light.position) - points
    reach = np.linalg.norm(towards, axis=-1)
    towards /= reach[:, None]
    lit_side = np.sum(normals * towards, -1) > 0
    shadow_starts = points + normals * offset_at(points)[:, None]
    blocked = np.stack([shape_distances(shape, shadow_starts, towards) for shape in shapes]
                       ).min(axis=0) < reach
    visible = (lit_side & ~blocked).astype(float)
    expected = np.zeros((len(rays), 3))
    expected[hit] = illuminate(points, normals, view_vectors(points, scene.camera,
                                                             scene.options.viewer),
                               LIT, [light], scene.ambient, scene.options.specular,
                               scene.options.power, visibility=[visible])
    shape = (scene.camera.height, scene.camera.width)
    expected_pixels = to_pixels(expected.reshape(shape + (3,))).astype(int)
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    # away from silhouettes and shadow edges: the same shape and shadow all round
    label = np.where(hit, owner, -1) * 2 + np.zeros(len(rays), int)
    label[hit] += visible.astype(int)
    label = label.reshape(shape)
    steady = np.ones(shape, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            steady &= np.roll(label, (dy, dx), axis=(0, 1)) == label
    steady[[0, -1], :] = steady[:, [0, -1]] = False
    off = np.abs(traced - expected_pixels).max(axis=-1)
    assert steady.sum() > 0.7 * steady.size and visible.min() == 0.0 < visible.max()
    assert off[steady].max() <= 1, (off[steady].max(), (off[steady] > 1).sum())


@pytest.mark.parametrize("scale", [1e-3, 1e5])
def test_a_scene_scaled_draws_the_same_picture(renderer, scale):
    """A sphere, a box and a cylinder on a plane under a point light, and the same scene 1e-3
    and 1e5 times as large (its camera and light moved with it): the same picture within a
    level but at a few pixels of edges. The rays' offsets follow each point's own magnitude,
    so no acne at 1e5 and no light leaking under objects at 1e-3; and a mesh 1e6 across far
    off beside the small scene changes nothing."""
    def scene_at(factor: float, extra: str = "") -> Scene:
        def at(*values: float) -> str:
            return " ".join(f"{value * factor:.12g}" for value in values)

        return _scene(f"sphere {at(0.8)} {at(-1, 0, 0.8)}\nbox {at(0.4, 0.8, 0, 1, 1.6, 0.7)}\n"
                      f"cylinder {at(0.3)} {at(1.2, -0.6, 0)} {at(1.2, -0.6, 1.2)}\n"
                      f"plane 0 0 0  0 0 1\n{extra}", f"light 1 point {at(3, -2, 5)}")

    def picture(scene: Scene, factor: float) -> np.ndarray:
        camera = replace(scene.camera, eye=tuple(np.array([0.0, -8.0, 3.0]) * factor),
                         look=(0.0, 0.0, 0.0))
        return renderer.render(replace(scene, camera=camera.with_size(120, 90)),
                               mode="trace")[..., :3].astype(int)

    unit = picture(scene_at(1.0), 1.0)
    scaled = picture(scene_at(scale), scale)
    off = np.abs(scaled - unit).max(axis=-1)
    assert np.percentile(off, 99.5) <= 1 and (off > 8).sum() <= 12, ((off > 8).sum(),
                                                                     off.max())
    assert unit.std() > 20
    far = 1e6 * scale
    beside = picture(scene_at(scale, f"triangle {far:.12g} {far:.12g} 0  {2 * far:.12g} "
                                     f"{far:.12g} 0  {far:.12g} {2 * far:.12g} 0"), scale)
    assert np.array_equal(beside, scaled)
