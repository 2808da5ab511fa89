"""The notes' interpolation problem 6, unrepresentative vertex normals, measured: on a
staircase, normals averaged across its sharp edges make treads and risers shade alike (the
steps vanish), and a crease angle gives back the contrast of the faces' own normals."""

from __future__ import annotations

import os
import warnings
from dataclasses import replace

import numpy as np
import pytest
from paths import SCENES

from wgshade.formats.rayfile import KEEP_FILE_CREASE, load_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.geometry.refine import pn_triangles, split_t_junctions

STAIRCASE = os.path.join(SCENES, "staircase.ray")


def tread_riser_contrast(renderer, crease, mode: str) -> float:
    """Mean intensity of the risers' pixels less the treads' (faces 2i, 2i + 1 make the
    profile's segment i: risers the even segments, treads the odd)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        scene = load_scene(STAIRCASE, crease=KEEP_FILE_CREASE if crease is None else crease)
    out = renderer.render(scene, mode=mode, outputs=("colour", "face"))
    intensity = out["colour"][..., :3].astype(float).mean(axis=-1)
    segment = out["face"] // 2
    risers = (out["face"] >= 0) & (segment % 2 == 0)
    treads = (out["face"] >= 0) & (segment % 2 == 1)
    assert risers.sum() > 500 and treads.sum() > 500
    return float(intensity[risers].mean() - intensity[treads].mean())


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
def test_averaged_normals_hide_the_steps_and_a_crease_shows_them(renderer, mode):
    faces_own = tread_riser_contrast(renderer, None, "flat")   # each polygon's own normal
    averaged = tread_riser_contrast(renderer, None, mode)
    creased = tread_riser_contrast(renderer, 60.0, mode)
    assert faces_own > 20
    assert abs(averaged) < 0.4 * faces_own      # the steps vanish in the shading
    assert abs(creased - faces_own) < 3         # split at the edges: the faces' contrast


SILHOUETTE = os.path.join(SCENES, "silhouette.ray")


def outline_error(renderer, level: int | None) -> float:
    """How far, in pixels, the drawn outline of the scene's unit sphere strays from the true
    one: the largest distance from the true outline of a pixel that the mesh covers and the
    sphere does not, or the other way round. The true outline is a circle about the
    picture's centre (the eye looks at the sphere's) of the radius of the sphere's tangent
    cone; a pixel is the sphere's where its centre's ray meets it, inside that circle."""
    scene = load_scene(SILHOUETTE)
    if level is not None:
        scene = replace(scene, objects=[replace(obj, mesh=pn_triangles(obj.mesh, level))
                                        for obj in scene.objects])
    camera = scene.camera
    covered = renderer.render(scene, outputs=("object",))["object"] >= 0
    rows, columns = np.indices(covered.shape)
    distance = np.hypot(columns + 0.5 - camera.width / 2, rows + 0.5 - camera.height / 2)
    focal = camera.height / 2 / np.tan(np.radians(camera.fov) / 2)
    true_radius = focal * np.tan(np.arcsin(1.0 / float(np.linalg.norm(camera.eye))))
    wrong = covered != (distance < true_radius)
    assert covered.sum() > 0.5 * np.pi * true_radius ** 2
    return float(np.abs(distance - true_radius)[wrong].max(initial=0.0))


def test_pn_triangles_round_the_coarse_spheres_polygonal_silhouette(renderer):
    flat_faces = outline_error(renderer, None)
    curved = outline_error(renderer, 8)
    # the faces' outline is a polygon, whose edges cut pixels off the circle
    assert flat_faces > 5.0
    # PN triangles stray from the sphere by under 0.6% of its radius (127 pixels)
    assert curved < 1.0


T_JUNCTION = os.path.join(SCENES, "t_junction.ray")


def t_junction_cracks(renderer, tolerance: float | None) -> tuple[float, int]:
    """The top strip's worst jump in intensity across the shared edge x = 0 (levels, the
    mean of each row's pixels within 2 pixels left of the edge against those right of it),
    and the count of background pixels inside the bottom strip's outline (its rows and
    columns of covered pixels, a pixel in from each end)."""
    scene = load_scene(T_JUNCTION)
    if tolerance is not None:
        scene = replace(scene, objects=[replace(obj, mesh=split_t_junctions(obj.mesh, tolerance))
                                        for obj in scene.objects])
    out = renderer.render(scene, outputs=("colour", "position", "object"))
    intensity = out["colour"][..., :3].astype(float).mean(axis=-1)
    x, y = out["position"][..., 0], out["position"][..., 1]
    pixel = 2.0 * 4.2 * np.tan(np.radians(scene.camera.fov) / 2) / scene.camera.height
    jumps = []
    for row in range(scene.camera.height):
        inside = (y[row] > 0.2) & (y[row] < 1.0)
        left = inside & (x[row] > -2 * pixel) & (x[row] < 0.0)
        right = inside & (x[row] > 0.0) & (x[row] < 2 * pixel)
        if left.any() and right.any():
            jumps.append(abs(intensity[row][right].mean() - intensity[row][left].mean()))
    assert len(jumps) > 50
    bottom = (out["object"] >= 0) & (y < -0.05)
    rows, columns = np.nonzero(bottom)
    box = (slice(rows.min() + 1, rows.max()), slice(columns.min() + 1, columns.max()))
    return max(jumps), int((out["object"][box] < 0).sum())


def test_a_t_junction_cracks_in_intensity_and_geometry_until_the_neighbour_is_split(renderer):
    jump, holes = t_junction_cracks(renderer, None)
    mended_jump, mended_holes = t_junction_cracks(renderer, 0.01)
    assert jump > 20 and holes > 20    # the edge seen two ways; the sliver the vertex opens
    assert mended_jump < 3 and mended_holes == 0


MOEBIUS = os.path.join(SCENES, "moebius.ray")
MOEBIUS_COLUMNS = 40   # segments along the strip, each 4 faces (2 across, 2 triangles each)


def moebius_seam_darkening(renderer, crease, mode: str) -> float:
    """How much darker the two columns of faces at the strip's seam are than the columns
    beside them (mean levels of their pixels)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        scene = load_scene(MOEBIUS, crease=KEEP_FILE_CREASE if crease is None else crease)
    out = renderer.render(scene, mode=mode, outputs=("colour", "face"))
    intensity = out["colour"][..., :3].astype(float).mean(axis=-1)
    column = np.where(out["face"] >= 0, out["face"] // 4, -1)
    seam = (column == 0) | (column == MOEBIUS_COLUMNS - 1)
    beside = (column == 1) | (column == MOEBIUS_COLUMNS - 2)
    assert seam.sum() > 300 and beside.sum() > 300
    return float(intensity[beside].mean() - intensity[seam].mean())


@pytest.mark.parametrize("mode", ["gouraud", "phong"])
def test_the_moebius_strips_seam_darkens_with_averaged_normals_until_a_crease_splits_it(
        renderer, mode):
    faces_own = moebius_seam_darkening(renderer, None, "flat")
    averaged = moebius_seam_darkening(renderer, None, mode)
    creased = moebius_seam_darkening(renderer, 60.0, mode)
    assert averaged > 25                    # the cancelled normals' dark band
    assert abs(creased - faces_own) < 6     # the faces' own shading, seam or not
