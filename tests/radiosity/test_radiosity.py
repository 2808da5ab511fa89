"""Radiosity against closed forms: the white furnace, form factors of rectangles and a disc,
reciprocity and an enclosure's sums; the Cornell box's colour bleeding; an interrupted solve;
elements cut finer where the solution bends, and pictures of them without T-junctions."""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest
from paths import SCENES

from wgshade.formats.rayfile import load_scene
from wgshade.formats.rayshade.tokens import SceneFileWarning
from wgshade.radiosity import solver as radiosity
from wgshade.radiosity.elements import ELEMENT_LEVELS, FINEST_LEVEL, mesh_elements
from wgshade.radiosity.solver import solve
from wgshade.scene.camera import Camera
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object, Scene
from wgshade.scene.options import RenderOptions


def square(corner, right, up, size=1.0) -> Mesh:
    """A square from `corner` along `right` and `up` (its normal right x up)."""
    corner, right, up = (np.asarray(v, float) for v in (corner, right, up))
    points = [corner, corner + size * right, corner + size * (right + up), corner + size * up]
    return Mesh(np.array(points), None, quads=np.array([[0, 1, 2, 3]]))


def emitter(mesh: Mesh) -> Object:
    return Object(mesh, Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0),
                                 emit=(1.0, 1.0, 1.0)))


def receiver(mesh: Mesh) -> Object:
    return Object(mesh, Material(ambient=(0, 0, 0), diffuse=(1, 1, 1), specular=(0, 0, 0)))


def shooters(scene: Scene, size: float, first: int) -> int:
    """How many patches the objects from `first` on are cut into."""
    elements = mesh_elements(scene, size)
    return len(elements.patch_corners) - elements.patch_starts[first]


def form_factor(renderer, receiving: Mesh, emitting: Mesh, size: float,
                blockers: tuple[Mesh, ...] = ()) -> tuple[float, float]:
    """F from the receiving surface to the emitting one (past black `blockers`), and the
    receiving area: after each emitting patch has shot once (and nothing else has), each
    receiving element's radiosity is rho F(dA -> emitter) with rho = 1."""
    black = Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0))
    scene = Scene(objects=[receiver(receiving), emitter(emitting)]
                  + [Object(mesh, black) for mesh in blockers], lights=[])
    shots = shooters(scene, size, 1) - (shooters(scene, size, 2) if blockers else 0)
    solution = solve(scene, size, residual=1e-9, max_shots=shots, device=renderer.device)
    elements = solution.elements
    mine = slice(0, elements.starts[1])
    area = elements.areas[mine].sum()
    return float((elements.areas[mine] * solution.radiosity[mine, 0]).sum() / area), area


def test_parallel_squares_form_factor_matches_the_closed_form(renderer):
    # two unit squares facing each other a unit apart: F = 0.19982
    x = y = 1.0
    closed = 2 / (math.pi * x * y) * (
        math.log(math.sqrt((1 + x * x) * (1 + y * y) / (1 + x * x + y * y)))
        + x * math.sqrt(1 + y * y) * math.atan(x / math.sqrt(1 + y * y))
        + y * math.sqrt(1 + x * x) * math.atan(y / math.sqrt(1 + x * x))
        - x * math.atan(x) - y * math.atan(y))
    below = square((0, 0, 0), (1, 0, 0), (0, 1, 0))          # facing +z
    above = square((0, 0, 1), (0, 1, 0), (1, 0, 0))          # facing -z
    found, _ = form_factor(renderer, below, above, 0.1)
    assert abs(found - closed) < 0.01 * closed


def test_a_blocker_across_the_shaft_shades_the_receiver_and_one_beside_it_does_not(renderer):
    # Occlusion in the form factors: a black square beside the squares' shaft changes
    # nothing (the closed form again), one across it lets no light through.
    below = square((0, 0, 0), (1, 0, 0), (0, 1, 0))
    above = square((0, 0, 1), (0, 1, 0), (1, 0, 0))
    unblocked, _ = form_factor(renderer, below, above, 0.1)
    beside = square((2, 0, 0.5), (1, 0, 0), (0, 1, 0))
    across = square((-0.5, -0.5, 0.5), (1, 0, 0), (0, 1, 0), size=2.0)
    assert form_factor(renderer, below, above, 0.1, (beside,))[0] == pytest.approx(
        unblocked, rel=1e-6)
    assert abs(unblocked - 0.19982) < 0.002
    assert form_factor(renderer, below, above, 0.1, (across,))[0] == 0.0


def grid(corner, right, up, size: float, cuts: int) -> Mesh:
    """A square as `square` has it, cut into cuts x cuts quads (2 cuts^2 triangles)."""
    corner, right, up = (np.asarray(v, float) for v in (corner, right, up))
    steps = np.linspace(0.0, size, cuts + 1)
    points = np.array([corner + a * right + b * up for b in steps for a in steps])
    at = np.arange((cuts + 1) ** 2).reshape(cuts + 1, cuts + 1)
    quads = np.stack([at[:-1, :-1], at[:-1, 1:], at[1:, 1:], at[1:, :-1]], axis=-1)
    return Mesh(points, None, quads=quads.reshape(-1, 4))


def test_blockers_of_many_triangles_in_groups_shade_as_one_of_two(renderer):
    # More occluders than a pair's bits (radiosity.OCCLUDER_GROUPS): in groups of several,
    # near each other; one across the shaft lets no light through, one beside it none less.
    below = square((0, 0, 0), (1, 0, 0), (0, 1, 0))
    above = square((0, 0, 1), (0, 1, 0), (1, 0, 0))
    unblocked, _ = form_factor(renderer, below, above, 0.1)
    beside = grid((2, 0, 0.5), (1, 0, 0), (0, 1, 0), 1.0, 6)
    across = grid((-0.5, -0.5, 0.5), (1, 0, 0), (0, 1, 0), 2.0, 6)
    scene = Scene(objects=[receiver(below), emitter(above), receiver(across)], lights=[])
    assert len(mesh_elements(scene, 0.1).occluders) > radiosity.OCCLUDER_GROUPS
    assert form_factor(renderer, below, above, 0.1, (beside,))[0] == pytest.approx(
        unblocked, rel=1e-6)
    assert form_factor(renderer, below, above, 0.1, (across,))[0] == 0.0


def test_perpendicular_rectangles_form_factor_and_reciprocity(renderer):
    # a 1 x 2 rectangle on the floor and a 1 x 1 square standing on its long edge's end
    floor = Mesh(np.array([[0, 0, 0], [1, 0, 0], [1, 2, 0], [0, 2, 0]], float),
                 None, quads=np.array([[0, 1, 2, 3]]))
    wall = square((0, 0, 0), (0, 0, 1), (1, 0, 0))           # x-z plane, facing +y
    common, wall_height, floor_depth = 1.0, 1.0, 2.0
    big_h, big_w = wall_height / common, floor_depth / common
    a = big_h * big_h + big_w * big_w
    closed = (1 / (math.pi * big_w)) * (
        big_w * math.atan(1 / big_w) + big_h * math.atan(1 / big_h)
        - math.sqrt(a) * math.atan(1 / math.sqrt(a))
        + 0.25 * math.log((1 + big_w ** 2) * (1 + big_h ** 2) / (1 + a)
                          * (big_w ** 2 * (1 + a) / ((1 + big_w ** 2) * a)) ** (big_w ** 2)
                          * (big_h ** 2 * (1 + a) / ((1 + big_h ** 2) * a)) ** (big_h ** 2)))
    floor_to_wall, floor_area = form_factor(renderer, floor, wall, 0.2)
    wall_to_floor, wall_area = form_factor(renderer, wall, floor, 0.2)
    assert abs(floor_to_wall - closed) < 0.01 * closed
    assert abs(floor_area * floor_to_wall - wall_area * wall_to_floor) \
        < 0.01 * floor_area * floor_to_wall


def test_differential_area_to_a_disc(renderer):
    from wgshade.geometry.primitives import disc

    radius, height = 1.0, 1.5
    lamp = disc(radius, np.array([0.0, 0.0, height]), np.array([0.0, 0.0, -1.0]), 64)
    spot = square((-0.005, -0.005, 0), (1, 0, 0), (0, 1, 0), 0.01)
    found, _ = form_factor(renderer, spot, lamp, 0.5)
    closed = radius ** 2 / (height ** 2 + radius ** 2)
    assert abs(found - closed) < 0.01 * closed


def inward_box(size: float = 1.0) -> Mesh:
    """A closed cube whose faces face inwards."""
    from wgshade.geometry.primitives import box

    outward = box(np.zeros(3), np.full(3, size))
    return Mesh(outward.vertices, None, quads=outward.quads[:, ::-1])


def test_an_enclosures_form_factors_sum_to_one(renderer):
    # one wall of a closed cube shoots once to the other five (rho = 1): the receivers'
    # area-weighted radiosity over the shooter's area is the sum of its form factors
    box = inward_box()
    walls = [Mesh(box.vertices, None, quads=box.quads[k:k + 1]) for k in range(6)]
    scene = Scene(objects=[emitter(walls[0])] + [receiver(wall) for wall in walls[1:]],
                  lights=[])
    solution = solve(scene, 0.2, residual=1e-9,
                     max_shots=len(mesh_elements(scene, 0.2).patch_corners)
                     - shooters(scene, 0.2, 1), device=renderer.device)
    elements = solution.elements
    rest = slice(elements.starts[1], None)
    total = (elements.areas[rest] * solution.radiosity[rest, 0]).sum() / elements.areas[
        :elements.starts[1]].sum()
    assert abs(total - 1.0) < 0.01


FURNACE_EMIT, FURNACE_RHO = 0.2, 0.6     # L = 0.2 / 0.4 = 0.5 on every wall
FURNACE = Scene(
    objects=[Object(inward_box(), Material(ambient=(0.3, 0.3, 0.3), specular=(0, 0, 0),
                                           diffuse=(FURNACE_RHO,) * 3, emit=(FURNACE_EMIT,) * 3))],
    lights=[], camera=Camera(eye=(0.5, 0.5, 0.5), look=(0.5, 1.0, 0.5), up=(0, 0, 1),
                             fov=100.0, width=64, height=64),
    options=RenderOptions(radiosity=True, patch_size=0.34))


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong", "trace"])
def test_the_white_furnace_gives_emit_over_one_minus_rho_everywhere(renderer, mode):
    # (one solution for the three modes: the renderer keeps it)
    emit, rho = FURNACE_EMIT, FURNACE_RHO
    image = renderer.render(FURNACE, mode=mode)
    expected = round(255 * emit / (1 - rho))
    assert np.abs(image[..., :3].astype(int) - expected).max() <= 1


@pytest.mark.parametrize("mode", ["flat", "gouraud", "phong", "trace"])
def test_the_solution_is_drawn_as_the_reference_model_draws_it_with_highlights(renderer, mode):
    """A quad under a point light: the solution (here the light's direct diffuse light per
    element) is each vertex's colour (in flat shading each element's); the picture is the numpy model's with the colours as
    the radiosity and the specular highlight on top. In the trace mode (the hybrid) the
    colour is the solution less the direct light, which the rays add per pixel (a Phong
    picture's local model, as nothing here reflects)."""
    from dataclasses import replace

    from scenes import assert_matches, expected_pixels, hits_for, quad_scene
    from wgshade.radiosity.shown import radiosity_scene

    # (flat shading compares the pixels inside its elements: larger ones, whose values differ
    # from the means of their corners' by up to 4 levels here)
    scene = quad_scene(mode=mode, radiosity=True, patch_size=1.5 if mode == "flat" else 0.25)
    drawn = radiosity_scene(scene, renderer.radiosity(scene), mode)
    drawn = replace(drawn, options=scene.options)
    hits = hits_for(drawn)
    image = renderer.render(scene)
    assert_matches(image, expected_pixels(drawn, hits, "phong" if mode == "trace" else mode),
                   hits.interior() if mode == "flat" else hits.smooth_interior())
    # the highlight is there: the same without specular is darker somewhere
    dull = renderer.render(replace(scene, objects=[replace(scene.objects[0], material=replace(
        scene.objects[0].material, specular=(0.0, 0.0, 0.0)))]))
    assert (image[..., :3].astype(int) - dull[..., :3]).max() > 20


def cornell(patch: float) -> Scene:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneFileWarning)
        scene = load_scene(os.path.join(SCENES, "cornell_box.ray"))
    from dataclasses import replace
    return replace(scene, options=replace(scene.options, patch_size=patch, residual=0.01))


def test_the_cornell_box_bleeds_red_and_green_onto_its_white_walls(renderer):
    """The back wall (white) beside the red wall is redder (red over green) than the lamp's
    direct light alone makes it, by 41% at a patch of 200 mm (asserted: 30%), and beside the
    green wall greener by 18% (asserted: 10%). Direct light alone: the solve stopped once the
    lamp's patches (the most unshot energy, so the first) have each shot once."""
    scene = cornell(200.0)
    solution = renderer.radiosity(scene)
    elements = solution.elements
    lamp_patches = elements.patch_starts[6] - elements.patch_starts[5]
    direct = solve(scene, 200.0, residual=1e-9, max_shots=lamp_patches, device=renderer.device)
    back_wall = slice(elements.starts[2], elements.starts[3])   # white, at z = 559.2
    x = elements.centres[back_wall, 0]

    def redness(values: np.ndarray) -> tuple[float, float]:
        near_red, near_green = values[x > 450].mean(axis=0), values[x < 100].mean(axis=0)
        return near_red[0] / near_red[1], near_green[1] / near_green[0]

    red, green = redness(solution.radiosity[back_wall])
    direct_red, direct_green = redness(direct.radiosity[back_wall])
    assert red > 1.3 * direct_red and green > 1.1 * direct_green
    # ambient-term shading has no such thing: a white wall is grey everywhere
    plain = renderer.render(scene, radiosity=False, mode="flat")
    middle = plain[100:150, 100:150, :3].astype(int)
    assert np.all(middle[..., 0] == middle[..., 1])


def test_kept_form_factors_give_the_solution_that_casting_again_gives(renderer, monkeypatch):
    """A patch shoots again as light comes back to it: its form factors (visibility rays
    and all) are kept from its first shot where they fit. With none kept, each shot casts
    its rays again: the same solution, shot for shot."""
    from wgshade.radiosity import solver as radiosity

    scene = cornell(200.0)
    # (every element traced: probes decide by the light of the shot that casts the factors)
    monkeypatch.setattr(radiosity, "PROBED_LIGHT", 0.0)
    kept = solve(scene, 200.0, residual=1e-3, device=renderer.device)
    monkeypatch.setattr(radiosity, "FACTOR_BYTES", 0)
    cast = solve(scene, 200.0, residual=1e-3, device=renderer.device)
    assert kept.shots == cast.shots and kept.shots > 2 * len(kept.elements.patch_areas)
    np.testing.assert_allclose(kept.radiosity, cast.radiosity, rtol=1e-5, atol=1e-7)


def test_a_dim_far_shooters_probes_decide_and_a_shadow_edge_between_them_is_traced(renderer):
    """A dim lamp far over a floor cut 4 x 4 (too dim for every element's own ray): where
    nothing is in the way its probes see it, and every element gets its unoccluded factor;
    where a blocker's shadow edge crosses the floor's patches, the probes disagree and each
    element is traced. Both against numpy: rho F (Lambert) B, times each element's
    visibility of the lamp's patches' centroids."""
    floor = square((0, 0, 0), (1, 0, 0), (0, 1, 0))
    lamp = square((0.4, 0.4, 3.0), (0, 1, 0), (1, 0, 0), size=0.2)
    # x < 0.41 at z = 1.5, half way: the shadow's edge near x = 0.32 on the floor, across the
    # floor's patches (cut 2 a side, their edges at x = 0.5); not at 0.4, where rays from the
    # elements' centres to the lamp's centroids pass through the edge itself
    blocker = Mesh(np.array([[-1, -1, 1.5], [0.41, -1, 1.5], [0.41, 2, 1.5], [-1, 2, 1.5]], float),
                   None, quads=np.array([[0, 1, 2, 3]]))
    emit = 0.01
    black = Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0))
    dim = Object(lamp, Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0),
                                emit=(emit,) * 3))
    for blockers in ((), (Object(blocker, black),)):
        scene = Scene(objects=[receiver(floor), dim, *blockers], lights=[])
        lamps = shooters(scene, 1.0, 1) - (shooters(scene, 1.0, 2) if blockers else 0)
        solution = solve(scene, 1.0, residual=1e-9, max_shots=lamps, device=renderer.device,
                         elements_cut=4)
        elements = solution.elements
        mine = slice(0, elements.starts[1])
        lamp_patches = elements.patch_corners[elements.patch_starts[1]:elements.patch_starts[2]]
        centres, normals = elements.centres[mine], elements.normals[mine]
        factors = lambert_form_factors(centres, normals, lamp_patches)
        # where each ray to a lamp patch's centroid crosses z = 1.5, and whether x > 0.41 there
        aims = lamp_patches.mean(axis=1)
        crossing = centres[:, None, :2] + 0.5 * (aims[None, :, :2] - centres[:, None, :2])
        seen = crossing[..., 0] > 0.41 if blockers else np.ones(factors.shape, bool)
        expected = emit * (factors * seen).sum(axis=1)
        assert 1.0 * emit * factors.max() < radiosity.PROBED_LIGHT   # dim: the probes decide
        np.testing.assert_allclose(solution.radiosity[mine, 0], expected, rtol=2e-3)
        if blockers:
            # the edge crosses patches: in those, elements lit and elements in shadow
            lit = expected > 0.0
            crossed = [patch for patch in range(elements.patch_starts[1])
                       if 0 < lit[elements.patch_of[mine] == patch].sum() < 16]
            assert len(crossed) >= 2


def test_probes_keep_the_cornell_box_within_a_level_or_so_of_every_element_traced(
        renderer, monkeypatch):
    """The probes' cost: far shooters dim enough to be decided by 4 elements' rays of 16
    can miss a shadow's edge between them. On the Cornell box, every patch cut 4 x 4, the
    solution against the one with every element traced."""
    scene = cornell(120.0)
    probed = solve(scene, 120.0, residual=1e-3, device=renderer.device, elements_cut=4)
    monkeypatch.setattr(radiosity, "PROBED_LIGHT", 0.0)
    traced = solve(scene, 120.0, residual=1e-3, device=renderer.device, elements_cut=4)
    levels = 255 * np.abs(np.clip(probed.radiosity, 0, 1) - np.clip(traced.radiosity, 0, 1))
    assert np.percentile(levels, 99.9) < 1.0 and levels.max() < 3.0
    assert levels.max() > 0.0     # (the probes did decide)


def test_an_interrupted_solve_keeps_what_it_has(renderer):
    scene = cornell(200.0)
    calls = []

    def interrupt(left: float, shots: int) -> None:
        calls.append(left)
        raise KeyboardInterrupt

    solution = solve(scene, 200.0, residual=1e-3, device=renderer.device, progress=interrupt)
    assert solution.interrupted and len(calls) == 1
    assert solution.residual == calls[0] and solution.residual > 1e-3
    assert solution.radiosity.max() > 0.0


def coloured_room() -> Scene:
    """A closed unit cube, inward: a lamp on the ceiling (emit 1, rho 0.2), walls of
    different reflectances and colours."""
    box = inward_box()
    colours = [(0.8, 0.8, 0.8), (0.7, 0.2, 0.1), (0.2, 0.6, 0.2), (0.5, 0.5, 0.7),
               (0.3, 0.3, 0.3), (0.2, 0.2, 0.2)]
    objects = []
    for k, colour in enumerate(colours):
        wall = Mesh(box.vertices, None, quads=box.quads[k:k + 1])
        up = wall.vertices[wall.faces].mean(axis=(0, 1))[2] > 0.99   # the ceiling
        objects.append(Object(wall, Material(ambient=(0, 0, 0), diffuse=colour,
                                             specular=(0, 0, 0),
                                             emit=(1.0, 0.9, 0.8) if up else (0, 0, 0))))
    return Scene(objects=objects, lights=[],
                 camera=Camera(eye=(0.5, 0.5, 0.5), look=(0.5, 1.0, 0.3), up=(0, 0, 1),
                               fov=110.0, width=96, height=96),
                 options=RenderOptions(mode="flat", radiosity=True, patch_size=0.5,
                                       residual=1e-4))


def lambert_form_factors(points: np.ndarray, normals: np.ndarray,
                         triangles: np.ndarray) -> np.ndarray:
    """(R, T): the form factor from each differential area to each triangle, wholly in
    front of it and unoccluded, by Lambert's contour integral (numpy)."""
    corners = triangles[None, :, :, :] - points[:, None, None, :]        # (R, T, 3, 3)
    corners /= np.linalg.norm(corners, axis=-1, keepdims=True)
    total = np.zeros(corners.shape[:2])
    for k in range(3):
        a, b = corners[:, :, k], corners[:, :, (k + 1) % 3]
        across = np.cross(a, b)
        length = np.linalg.norm(across, axis=-1)
        angle = np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0))
        cosine = np.sum(normals[:, None, :] * across, axis=-1) / np.maximum(length, 1e-300)
        total += np.where(length > 1e-12, angle * cosine, 0.0)
    return np.abs(total) / (2.0 * np.pi)


def test_a_shooter_that_can_block_rays_is_seen_at_a_grazing_angle(renderer):
    """An emitter with something behind it can block rays (it is one of the occluders), so
    the rays to it stop off its surface: along its normal, as far as they start off the
    receiver. Seen from a receiver facing it 76 degrees off its normal, each element gets
    its unoccluded factor (Lambert, numpy); stopped a distance short along the ray, the rays
    met the emitter itself and it gave nothing."""
    receiving = square((0, 0, 0), (1, 0, 0), (0, 1, 0))                 # facing +z
    lamp = square((2, 0, 0.5), (0, 1, 0), (1, 0, 0))                    # facing -z
    behind = square((10, 0, 1), (0, 1, 0), (1, 0, 0))                   # above the lamp
    black = Material(ambient=(0, 0, 0), diffuse=(0, 0, 0), specular=(0, 0, 0))
    scene = Scene(objects=[receiver(receiving), emitter(lamp), Object(behind, black)],
                  lights=[])
    elements = mesh_elements(scene, 0.25)
    lamps = slice(elements.patch_starts[1], elements.patch_starts[2])
    assert len(elements.occluders) == 2     # the lamp's triangles
    solution = solve(scene, 0.25, residual=1e-9, max_shots=shooters(scene, 0.25, 1)
                     - shooters(scene, 0.25, 2), device=renderer.device)
    mine = slice(0, elements.starts[1])
    expected = lambert_form_factors(elements.centres[mine], elements.normals[mine],
                                    elements.patch_corners[lamps]).sum(axis=1)
    # (the factors kept as 16-bit floats, the device's in 32 bits)
    np.testing.assert_allclose(solution.radiosity[mine, 0], expected, rtol=5e-3)


def test_the_solution_matches_numpys_direct_solve_of_the_same_system(renderer):
    """In a convex room nothing is occluded, so the system the device solves is
    L_e = emit_e + rho_e sum_p F(e -> p) mean_p(L): numpy builds F by Lambert's formula and
    solves it directly; the flat picture of each element against it, within 1 level."""
    scene = coloured_room()
    solution = renderer.radiosity(scene)
    elements = solution.elements
    factors = lambert_form_factors(elements.centres, elements.normals, elements.patch_corners)
    patch_of = elements.patch_of
    factors[np.arange(len(elements.areas)), patch_of] = 0.0
    # mean over a patch's elements, area-weighted: (P, E)
    mean = np.zeros((len(elements.patch_corners), len(elements.areas)))
    mean[patch_of, np.arange(len(elements.areas))] = elements.areas
    mean /= mean.sum(axis=1, keepdims=True)
    expected = np.empty_like(elements.emission)
    for channel in range(3):
        system = np.eye(len(elements.areas)) - elements.reflectance[:, channel, None] * (
            factors @ mean)
        expected[:, channel] = np.linalg.solve(system, elements.emission[:, channel])
    np.testing.assert_allclose(solution.radiosity, expected, atol=1.0 / 255)
    out = renderer.render(scene, outputs=("colour", "object", "face"))
    drawn = out["object"] >= 0
    shown_from = np.concatenate(elements.shown_from)   # the picture's faces' elements
    faces_before = np.cumsum([0] + [len(mesh.faces) for mesh in elements.meshes])
    index = shown_from[faces_before[out["object"][drawn]] + out["face"][drawn]]
    wanted = np.round(255 * np.clip(expected[index], 0, 1))
    assert drawn.sum() > 0.9 * drawn.size
    assert np.abs(out["colour"][drawn][:, :3] - wanted).max() <= 1


def test_a_closed_room_absorbs_what_its_lamp_emits(renderer):
    """Energy: in a closed room nothing escapes, so the power emitted equals the power the
    surfaces absorb, (1 - rho) times the irradiance (L - emit) / rho, plus what is still
    unshot: within 0.5%."""
    scene = coloured_room()
    solution = renderer.radiosity(scene)
    e = solution.elements
    emitted = (e.emission * e.areas[:, None]).sum(axis=0)
    irradiance = (solution.radiosity - e.emission) / e.reflectance
    absorbed = ((1.0 - e.reflectance) * irradiance * e.areas[:, None]).sum(axis=0)
    assert np.all(np.abs(absorbed - emitted) < 0.005 * emitted)


def test_what_radiosity_leaves_out_is_said(renderer):
    from wgshade.scene.errors import SceneWarning

    lamp = Scene(objects=[emitter(square((0, 0, 0), (1, 0, 0), (0, 1, 0)))],
                 camera=Camera(eye=(0.5, 0.5, 2), look=(0.5, 0.5, 0), up=(0, 1, 0), width=16,
                               height=16))
    with pytest.warns(SceneWarning, match="'emit' is drawn with radiosity only"):
        renderer.render(lamp)
    tinted = square((0, 0, 0), (1, 0, 0), (0, 1, 0))
    tinted.colours = np.ones((4, 3))
    room = Scene(objects=[Object(tinted, Material(emit=(1, 1, 1)))], lights=[],
                 camera=lamp.camera, options=RenderOptions(radiosity=True, patch_size=0.5))
    with pytest.warns(SceneWarning, match="vertex colours are not drawn"):
        renderer.render(room)


def shadowed_floor() -> Scene:
    """A grey 2 x 2 floor lit by a point light high above, a small square card (rho 0)
    between them: its shadow's edge runs across the floor."""
    floor = square((-1.0, -1.0, 0.0), (1, 0, 0), (0, 1, 0), 2.0)
    card = square((-0.25, -0.25, 0.5), (0, 1, 0), (1, 0, 0), 0.5)   # facing down
    return Scene(objects=[Object(floor, Material(ambient=(0, 0, 0), diffuse=(0.5, 0.5, 0.5),
                                                 specular=(0, 0, 0))),
                          Object(card, Material(ambient=(0, 0, 0), diffuse=(0, 0, 0),
                                                specular=(0, 0, 0)))],
                 lights=[Light.point((0.1, 0.05, 3.0))])


def test_patches_are_cut_finer_where_the_shadow_edge_crosses_them(renderer):
    """Every floor patch that the card's shadow edge crosses (some of its elements lit,
    some not) is cut 4 x 4 after the first pass; most of the floor stays 2 x 2."""
    solution = solve(shadowed_floor(), 0.25, device=renderer.device)
    elements = solution.elements
    floor = slice(elements.patch_starts[0], elements.patch_starts[1])
    lit = solution.direct[:, 0] > 1e-6
    patches = elements.patch_of[:elements.starts[1]]
    crossed = np.zeros(len(elements.patch_areas), bool)
    some_lit = np.bincount(patches, lit[:elements.starts[1]], len(crossed)) > 0
    some_dark = np.bincount(patches, ~lit[:elements.starts[1]], len(crossed)) > 0
    crossed = some_lit & some_dark
    assert crossed[floor].sum() >= 8   # the shadow's edge, 4 sides of it
    assert np.all(elements.levels[crossed] == FINEST_LEVEL)
    assert np.mean(elements.levels[floor] == ELEMENT_LEVELS[0]) > 0.5


def test_pictures_of_coarse_and_fine_elements_have_no_t_junctions(renderer):
    """Where 2 x 2 elements meet 4 x 4 ones, the coarse ones are split at the fine ones'
    corners: every edge inside the floor has a face either side, and the floor's open edges
    are its outline (a T-junction would leave a long edge and two short ones all open)."""
    solution = solve(shadowed_floor(), 0.25, device=renderer.device)
    mesh = solution.elements.meshes[0]
    assert len(set(solution.elements.levels[:solution.elements.patch_starts[1]])) == 2
    edges = np.sort(mesh.faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    assert counts.max() == 2
    open_edges = unique[counts == 1]
    length = np.linalg.norm(mesh.vertices[open_edges[:, 0]] - mesh.vertices[open_edges[:, 1]],
                            axis=1).sum()
    assert abs(length - 8.0) < 1e-6
    areas = np.linalg.norm(np.cross(*(mesh.vertices[mesh.faces[:, k]] - mesh.vertices[
        mesh.faces[:, 0]] for k in (1, 2))), axis=1) / 2
    assert abs(areas.sum() - 4.0) < 1e-6


def open_quad_scene(towards_light: bool, eye: tuple[float, float, float]) -> Scene:
    """A 2 x 2 open quad at z = 0 (wound to face the point light above it, or away from it)
    lit by a point light at z = 1.5, seen from `eye`."""
    right, up = ((1, 0, 0), (0, 1, 0)) if towards_light else ((0, 1, 0), (1, 0, 0))
    quad = square((-1.0, -1.0, 0.0), right, up, 2.0)
    grey = Material(ambient=(0, 0, 0), diffuse=(0.8, 0.7, 0.6), specular=(0, 0, 0))
    return Scene(objects=[Object(quad, grey)], lights=[Light.point((0.3, 0.2, 1.5))],
                 camera=Camera(eye=eye, look=(0, 0, 0), up=(0, 0, 1), fov=60.0, width=48,
                               height=48),
                 options=RenderOptions(radiosity=True, patch_size=0.5))


def test_an_open_quad_is_lit_on_the_side_facing_the_light_whichever_way_it_is_wound(renderer):
    """Surfaces are two-sided, as in Rayshade: an open quad receives and reflects on both
    sides. Wound towards the light or away from it, the side facing the light has the point
    light's direct light, rho I cos(theta) (the closed form, numpy: the lone quad reflects
    nothing onto itself), the other side none; the pictures of both windings are the same,
    from the light's side (lit) and from the other side (dark), in every shaded mode."""
    light = np.array([0.3, 0.2, 1.5])
    for towards in (True, False):
        scene = open_quad_scene(towards, (0.5, -2.5, 2.0))
        solution = solve(scene, 0.5, residual=1e-6, device=renderer.device)
        e = solution.elements
        to_light = light - e.centres
        cosine = np.sum(e.normals * to_light, axis=1) / np.linalg.norm(to_light, axis=1)
        facing = cosine > 0.0
        assert e.areas[facing].sum() == pytest.approx(4.0)      # the whole quad, lit side
        closed = np.array([0.8, 0.7, 0.6]) * cosine[facing, None]
        np.testing.assert_allclose(solution.radiosity[facing], closed, rtol=1e-5, atol=1e-7)
        assert np.abs(solution.radiosity[~facing]).max(initial=0.0) < 1e-7
    for eye, lit in (((0.5, -2.5, 2.0), True), ((0.5, -2.5, -2.0), False)):
        for mode in ("flat", "gouraud", "phong", "trace"):
            towards, away = (renderer.render(open_quad_scene(wound, eye), mode=mode)
                             [..., :3].astype(int) for wound in (True, False))
            assert np.abs(towards - away).max() <= 1, (mode, eye)
            assert (towards.max() > 100) == lit, (mode, eye)


def under(points: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Whether each point (x, z) lies in the convex polygon `top` (its corners' x, z)."""
    turns = np.stack([(b[0] - a[0]) * (points[:, 1] - a[1]) - (b[1] - a[1]) * (points[:, 0] - a[0])
                      for a, b in zip(top, np.roll(top, -1, axis=0))])
    return np.all(turns >= 0.0, axis=0) | np.all(turns <= 0.0, axis=0)


def test_two_sided_surfaces_keep_the_cornell_box_within_a_level_of_its_one_sided_solve(
        renderer):
    """The Cornell box's polygons are open, so two-sided: the blocks' faces receive inside the
    blocks too and the lamp on its back. What the room shows stays as the one-sided solve
    (every polygon receiving on its front alone: `cull`) has it, within a level, but for
    the floor's elements that reach under a block: patches that cross a block's foot shoot
    from their whole area, into the block as out of it (radiosity's light leak)."""
    from dataclasses import replace

    scene = cornell(120.0)
    one_sided = replace(scene, objects=[replace(obj, cull=True) for obj in scene.objects])
    both = solve(scene, 120.0, residual=1e-3, device=renderer.device)
    front = solve(one_sided, 120.0, residual=1e-3, device=renderer.device)
    elements, count = both.elements, front.elements.starts[-1]
    assert len(elements.twins) > 0 and len(front.elements.twins) == 0
    assert np.array_equal(elements.levels[:len(front.elements.levels)], front.elements.levels)
    # the blocks' tops, objects 6 and 11 of the file
    tops = [scene.objects[k].mesh.vertices[:, [0, 2]] for k in (6, 11)]
    corners = np.concatenate([elements.corners[:count], elements.centres[:count, None]], axis=1)
    reaching = np.zeros(count, bool)
    reaching[:elements.starts[1]] = np.any([under(corners[:elements.starts[1]].reshape(-1, 3)[
        :, [0, 2]], top).reshape(-1, 4).any(axis=1) for top in tops], axis=0)
    assert reaching.sum() < 0.25 * elements.starts[1]    # (the blocks' feet: 17% of the floor)
    # and the ceiling's elements over the lamp (object 5), 0.1 mm above its back: they see
    # its back, where the one-sided solve leaves them dark (the camera sees neither)
    lamp = scene.objects[5].mesh.vertices[:, [0, 2]]
    ceiling = slice(elements.starts[1], elements.starts[2])
    reaching[ceiling] = under(corners[ceiling].reshape(-1, 3)[:, [0, 2]], lamp
                              ).reshape(-1, 4).any(axis=1)
    levels = 255 * np.abs(np.clip(both.radiosity[:count], 0, 1)
                          - np.clip(front.radiosity, 0, 1)).max(axis=1)
    assert levels[~reaching].max() < 1.0
