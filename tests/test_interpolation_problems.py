"""The notes' interpolation problem 6, unrepresentative vertex normals, measured: on a
staircase, normals averaged across its sharp edges make treads and risers shade alike (the
steps vanish), and a crease angle gives back the contrast of the faces' own normals."""

from __future__ import annotations

import os
import warnings

import pytest

from wgshade.rayfile import KEEP_FILE_CREASE, SceneFileWarning, load_scene

STAIRCASE = os.path.join(os.path.dirname(__file__), "..", "scenes", "staircase.ray")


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
