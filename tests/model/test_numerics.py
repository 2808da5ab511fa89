"""The model's edge cases on the device, against the reference: defined results, never NaN."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from scenes import PLASTIC, assert_matches, expected_pixels, hits_for, quad_scene
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.objects import Mesh, Object


def _with_material(scene, **changes):
    scene.objects[0] = Object(scene.objects[0].mesh, replace(PLASTIC, **changes))
    return scene


@pytest.mark.parametrize("case", ["specpow 0", "N.L exactly 0", "light at the surface",
                                  "no attenuation coefficients", "L = -V", "zero normals"])
def test_edge_cases_match_the_reference(renderer, case):
    if case == "specpow 0":
        scene = _with_material(quad_scene(mode="phong"), specpow=0.0)
    elif case == "N.L exactly 0":
        scene = quad_scene(mode="phong", lights=[Light.point((5.0, 0.5, 0.0))])
    elif case == "light at the surface":
        # At a corner, where Gouraud evaluates the model with d = 0 exactly. (Inside the face
        # N.L = 0 everywhere, the model's edge: see _either_side_of_the_face.)
        scene = quad_scene(mode="phong", lights=[Light.point((1.0, 1.0, 0.0), (1, 1, 1),
                                                             attenuation=(0.0, 0.0, 1.0))])
    elif case == "no attenuation coefficients":
        scene = quad_scene(mode="phong", lights=[Light.point((0.3, 0.2, 0.8), (1, 1, 1),
                                                             attenuation=(0.0, 0.0, 0.0))])
    elif case == "L = -V":
        eye = np.array([0.3, -2.4, 2.2])
        scene = quad_scene(mode="phong", viewer="infinite",
                           lights=[Light.directional(tuple(-eye))])
    else:  # a normal of zero length in the file is repaired; a computed zero stays zero
        scene = quad_scene(mode="gouraud")
    hits = hits_for(scene)
    for mode in ("flat", "gouraud", "phong"):
        image = renderer.render(scene, mode=mode)
        mask = hits.interior(1) if mode == "flat" else hits.smooth_interior()
        if case == "light at the surface" and mode == "phong":
            image = _either_side_of_the_face(image, scene, hits)
        assert_matches(image, expected_pixels(scene, hits, mode), mask)
    # No NaN anywhere: a NaN would become the peak of `frame` and darken the whole picture.
    framed = renderer.render(scene, mode="phong", normalise="frame")
    assert framed[..., :3].max() == 255


def _either_side_of_the_face(image: np.ndarray, scene, hits) -> np.ndarray:
    """With the light in the face's plane, N.L is 0 at the exact point, but Phong lights the
    point that the pixel's depth gives back, a rounding error above or below the face, where
    the specular term (zero only while N.L <= 0) is on or off. Each pixel must be what the
    reference says a hair above or below the face; those that match one of the two are
    replaced by the exact point's value, so any other error still fails."""
    normal = np.array([0.0, 0.0, 1.0])   # the quad's
    exact = expected_pixels(scene, hits, "phong").astype(int)
    result = image.copy()
    for side in (1.0, -1.0):
        nudged = replace(hits, points=hits.points + side * 1e-6 * normal)
        near = np.abs(image[..., :3].astype(int)
                      - expected_pixels(scene, nudged, "phong").astype(int)).max(-1) <= 1
        result[..., :3][near] = exact[near]
    return result


def test_huge_but_representable_scenes_render_without_nan(renderer):
    scale = 1e15
    vertices = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], float) * scale
    scene = quad_scene(mode="phong", lights=[Light.point((0.2 * scale, 0.1 * scale, scale))])
    scene.objects[0] = Object(Mesh(vertices, np.array([[0, 1, 2], [0, 2, 3]])), PLASTIC)
    scene.camera.eye = (0.3 * scale, -2.4 * scale, 2.2 * scale)
    image = renderer.render(scene, normalise="frame")
    hits = hits_for(scene)
    assert image[..., :3].max() == 255 and hits.smooth_interior().sum() > 1000
    assert (image[hits.smooth_interior()][:, :3].max(axis=-1) > 0).all()


def test_coordinates_beyond_single_precision_are_refused():
    with pytest.raises(InputError, match="too large"):
        Mesh(np.array([[0, 0, 0], [1e30, 0, 0], [0, 1, 0]]), np.array([[0, 1, 2]]))
    with pytest.raises(InputError, match="too large"):
        Light.point((1e25, 0.0, 0.0))
