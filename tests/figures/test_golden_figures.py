"""The demo's figures, small, against approved pictures (tests/golden/) with wgshade's own
pytest plugin. These catch a change in what the figures look like; whether they are right
is what the numpy reference tests check. After a change meant to alter a figure, look at
wgshade-report/ and approve with `pytest tests/test_golden_figures.py --wgshade-update`."""

from __future__ import annotations

import os

import pytest
from paths import SCENES

from wgshade.scene.options import NORMALISE_MODES

SIZE = (96, 72)

FIGURES = [
    *[(f"four_modes-{mode}", "four_modes.ray", {"mode": mode})
      for mode in ("wireframe", "flat", "gouraud", "phong")],
    ("brass", "brass.ray", {}),
    ("brass-blinn-approx", "brass.ray", {"specular": "blinn", "power": "approx"}),
    ("attenuation", "attenuation.ray", {}),
    *[(f"several_lights-{mode}", "several_lights.ray", {"normalise": mode})
      for mode in NORMALISE_MODES if mode != "sequence"],
    ("p0_triangle", "p0_triangle.ray", {"mode": "gouraud"}),
    ("sphere_344_averaged", "sphere_344_averaged.ray", {"mode": "flat"}),
    ("orientation", "orientation.ray", {}),
    ("screen_interpolation", "slanted_quad.ray", {"interpolation": "screen"}),
    ("brass_floor-trace", "brass_floor.ray", {"mode": "trace"}),
    ("glass_spheres-trace", "glass_spheres.ray", {"mode": "trace"}),
    ("physical_brass", "physical_brass.ray", {"model": "physical"}),
    ("fresnel_spheres-trace", "fresnel_spheres.ray", {"mode": "trace"}),
    ("physical_brass-schlick-gouraud", "physical_brass.ray",
     {"model": "physical", "fresnel": "schlick", "mode": "gouraud"}),
    ("moebius", "moebius.ray", {}),
    ("silhouette", "silhouette.ray", {}),
    ("t_junction", "t_junction.ray", {}),
    ("brass-table", "brass.ray", {"power": "table"}),
    ("cornell_box", "cornell_box.ray", {"patch_size": 200.0, "residual": 0.01}),
    ("csg-trace", "csg.ray", {"mode": "trace"}),
    ("lantern-trace", "lantern.ray", {"mode": "trace"}),
    ("lantern-gouraud", "lantern.ray", {"mode": "gouraud"}),
]


# A level off, in a few pixels, is allowed: another CPU's llvmpipe may round differently.
@pytest.mark.wgshade_golden(max_diff=1, max_fraction=0.005)
@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("name, scene, options", FIGURES, ids=[name for name, *_ in FIGURES])
def test_demo_figure(golden_picture, name, scene, options):
    golden_picture.check(name, os.path.join(SCENES, scene), size=SIZE, **options)
