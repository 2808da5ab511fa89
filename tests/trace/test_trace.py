"""The trace mode's shadows against an independent numpy ray tracer: which points see each
light, by brute force over every triangle, and the model lit by those alone."""

from __future__ import annotations

import numpy as np
import pytest
from paths import RAYSHADE
from reference import same_within
from traced import (
    BALL,
    FLOOR,
    OffsetRule,
    ball_on_floor,
    light_path,
    nearest,
    offset_rule,
    traced_reference,
)

from wgshade.geometry.mesh import vertex_normals
from wgshade.geometry.primitives import icosphere
from wgshade.model.illumination import fresnel, illuminate, normalise, to_pixels
from wgshade.scene.errors import SceneWarning
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Object, Scene

LIGHTS = [Light.point((2.0, -1.0, 4.0), (0.9, 0.85, 0.8)),
          Light.directional((-1.0, -0.5, 1.0), (0.3, 0.3, 0.4))]


def test_shadows_match_the_numpy_ray_tracer(renderer):
    scene = ball_on_floor(LIGHTS)
    image = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep, visibility = traced_reference(scene)
    # both lights cast a shadow on the floor in view, and their shadows overlap
    on_floor_in_shadow = [(v == 0) & keep for v in visibility]
    assert all(mask.sum() > 30 for mask in on_floor_in_shadow)
    assert (on_floor_in_shadow[0] & on_floor_in_shadow[1]).sum() > 2
    difference = np.abs(image - expected.astype(int))[keep]
    assert keep.sum() > 2000 and difference.max() <= 1, difference.max()
    # and the raster Phong picture of the same scene has no shadow there
    phong = renderer.render(scene, mode="phong")[..., :3].astype(int)
    assert np.abs(phong - image)[on_floor_in_shadow[0]].max() > 40


@pytest.mark.parametrize("ball", [BALL, Material(reflect=0.6), Material(transp=0.8,
                                                                        index=1.4)],
                         ids=["plain", "mirror", "glass"])
def test_one_object_alone_is_traced(renderer, ball):
    """A scene of one object (one material: lavapipe's compiler crashed on its output pass)."""
    scene = ball_on_floor(LIGHTS)
    scene = Scene(objects=[Object(scene.objects[0].mesh, ball)], lights=LIGHTS,
                  camera=scene.camera)
    image = renderer.render(scene, mode="trace")[..., :3].astype(int)
    if ball is BALL:   # nothing to shadow, mirror or see through: the numpy reference
        expected, keep, _ = traced_reference(scene)
        assert keep.sum() > 200
        assert np.abs(image - expected.astype(int))[keep].max() <= 1
    assert image.max() > 50


def test_noshadow_on_a_light_and_on_a_surface(renderer):
    from dataclasses import replace

    # a light with noshadow casts none: traced, the scene is the raster Phong picture
    unshadowed = ball_on_floor([replace(LIGHTS[0], shadows=False)])
    np.testing.assert_array_equal(renderer.render(unshadowed, mode="trace"),
                                  renderer.render(unshadowed, mode="phong"))
    # a floor that is never in shadow (it still casts shadows: the reference says so)
    never = ball_on_floor(LIGHTS, floor=replace(FLOOR, shadowed=False))
    traced = renderer.render(never, mode="trace")[..., :3].astype(int)
    expected, keep, visibility = traced_reference(never)
    assert np.abs(traced - expected.astype(int))[keep].max() <= 1
    phong = renderer.render(never, mode="phong")[..., :3].astype(int)
    would_be_shadow = keep & (visibility[0] == 0)
    assert would_be_shadow.sum() > 30
    # where the ball would shadow the floor, the floor is lit as in raster Phong
    assert (would_be_shadow & (np.abs(traced - phong).max(axis=-1) == 0)).sum() > 30


@pytest.mark.parametrize("normalise", ["frame", "clamp"])
def test_trace_mode_keeps_the_normalisations(renderer, normalise):
    scene = ball_on_floor(LIGHTS)
    traced = renderer.render(scene, mode="trace", normalise=normalise)
    assert traced.shape[:2] == (72, 96)
    if normalise == "frame":
        assert traced[..., :3].max() == 255


def test_shadows_match_rayshades_own_picture(renderer):
    """tests/rayshade/shadow.png is Rayshade 4.0's picture of shadow.ray (ray -S 1 -j): two
    boxes' shadows from a point light and a light at infinity. With the principal point moved
    a pixel (Rayshade samples pixel i at i - 0.5) the same rays give the same picture, within
    Rayshade's truncation where wgshade rounds."""
    import os
    from dataclasses import replace

    import imageio.v3 as iio

    from wgshade.formats.rayfile import load_scene

    folder = RAYSHADE
    scene = load_scene(os.path.join(folder, "shadow.ray"), mode="trace")
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    traced = renderer.render(replace(scene, camera=camera), mode="trace")[..., :3].astype(int)
    rayshade = iio.imread(os.path.join(folder, "shadow.png")).astype(int)
    assert np.abs(traced - rayshade).max() <= 1
    raster = renderer.render(replace(scene, camera=camera), mode="phong")[..., :3].astype(int)
    assert (np.abs(raster - rayshade).max(axis=-1) > 20).sum() > 200   # the shadows


# ----- mirror reflection

def light_through(points: np.ndarray, normals: np.ndarray, light: Light, vertices: np.ndarray,
                  faces: np.ndarray, offset_at: OffsetRule, materials: list[Material],
                  face_object: np.ndarray, smooth: np.ndarray) -> np.ndarray:
    """(N, 3): how much of the light reaches each point, Rayshade's transparent shadows: the
    segment towards the light continues through surfaces with transp, scaled by transp x body
    at each and by extinct^distance inside a solid; an opaque surface stops it."""
    direction, reach = light_path(points, light, offset_at)
    side = np.where(np.sum(normals * direction, axis=-1, keepdims=True) >= 0, normals, -normals)
    origin = points + side * offset_at(points)[:, None]
    seen = np.ones((len(points), 3))
    inside = np.ones(len(points))
    going = np.sum(normals * direction, axis=-1) > 0   # turned away: no ray (no light anyway)
    for _ in range(16):
        if not going.any():
            break
        t, face, uv = nearest(origin[going], direction[going], vertices, faces)
        rows = np.flatnonzero(going)
        blocked = face >= 0
        blocked &= t < reach[rows]
        going[rows[~blocked]] = False
        rows, t, face, uv = rows[blocked], t[blocked], face[blocked], uv[blocked]
        transp = np.array([materials[o].transp for o in face_object[face]])
        body = np.array([materials[o].body for o in face_object[face]]).reshape(-1, 3)
        extinct = np.array([materials[o].extinct for o in face_object[face]])
        opaque = transp < 1e-5
        seen[rows[opaque]] = 0.0
        going[rows[opaque]] = False
        keep = ~opaque
        rows, t, face, uv = rows[keep], t[keep], face[keep], uv[keep]
        seen[rows] *= (inside[rows] ** t)[:, None] * transp[keep, None] * body[keep]
        w = np.column_stack([1 - uv[:, 0] - uv[:, 1], uv])
        shading = np.einsum("nk,nkj->nj", w, smooth[faces[face]])
        entering = np.sum(shading * direction[rows], axis=-1) < 0
        inside[rows] = np.where(entering, extinct[keep], 1.0)
        at = origin[rows] + direction[rows] * t[:, None]
        step = offset_at(at)
        origin[rows] = at + direction[rows] * step[:, None]
        reach[rows] -= t + step
        dark = np.all(seen[rows] < 1e-5, axis=-1)
        seen[rows[dark]] = 0.0
        going[rows[dark]] = False
    return seen


def tree_reference(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Expected pixels of the trace mode down Rayshade's ray tree (shade.c): each hit's local
    colour (with transparent shadows) weighted by the ray's share, the transmitted ray with
    transp x body (Snell's law; on total internal reflection added to the reflected one), the
    mirrored ray with reflect x specular, extinct^distance inside solids, cut off as Rayshade
    does. Also the pixels away from edges: where the object hit at every level, and each hit's
    shadows, are the same over a pixel's neighbours."""
    meshes = [obj.mesh for obj in scene.objects]
    materials = [obj.material for obj in scene.objects]
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes])
    first_faces = np.cumsum([0] + [len(m.faces) for m in meshes])
    vertices = np.concatenate([m.vertices for m in meshes]).astype(np.float64)
    faces = np.concatenate([m.faces + o for m, o in zip(meshes, offsets)])
    face_object = np.searchsorted(first_faces, np.arange(len(faces)), side="right") - 1
    smooth = np.concatenate([vertex_normals(m) for m in meshes]).astype(np.float64)
    offset_at = offset_rule(vertices, scene.camera.eye)
    options = scene.options
    height, width = scene.camera.height, scene.camera.width
    origins, directions = scene.camera.pixel_rays()
    count = height * width
    colour = np.zeros((count, 3))
    labels = np.zeros(count, np.int64)
    # pending rays: pixel, origin, direction, weight, share, depth, medium (index, extinct)
    batches = [(np.arange(count), np.broadcast_to(origins, (count, 3)).copy(),
                directions.reshape(-1, 3), np.ones((count, 3)), np.ones((count, 3)),
                -1, np.ones((count, 2)))]
    primary = True
    while batches:
        pixel, at, direction, weight, share, depth, medium = batches.pop()
        t, face, uv = nearest(at, direction, vertices, faces)
        hit = face >= 0
        extinct = medium[:, 1]
        travelled = np.where(hit, t, 1e14)
        weight = weight * np.where(extinct != 1.0, extinct ** travelled, 1.0)[:, None]
        np.add.at(colour, pixel[~hit], weight[~hit] * scene.background)
        obj = np.where(hit, face_object[np.maximum(face, 0)], -1)
        np.add.at(labels, pixel, (obj + 2) * (depth + 7) * 1009)
        if primary:
            labels[pixel] += (obj + 1) * 7919
        primary = False
        pixel, at, direction, weight, share, medium = (pixel[hit], at[hit], direction[hit],
                                                       weight[hit], share[hit], medium[hit])
        face, uv, t, obj = face[hit], uv[hit], t[hit], obj[hit]
        points = at + direction * t[:, None]
        w = np.column_stack([1 - uv[:, 0] - uv[:, 1], uv])
        shading = normalise(np.einsum("nk,nkj->nj", w, smooth[faces[face]]))
        entering = np.sum(shading * direction, axis=-1) < 0
        facing = np.where(entering[:, None], shading, -shading)
        seen = [light_through(points, facing, light, vertices, faces, offset_at, materials,
                              face_object, smooth) for light in scene.lights]
        for index, light_seen in enumerate(seen):
            np.add.at(labels, pixel, (light_seen.sum(axis=-1) > 0).astype(np.int64)
                      * (index + 3) * 104729 * (depth + 2))
        reflectivity = np.zeros((len(points), 3))
        intensity = np.zeros((len(points), 3))
        index_here = np.array([materials[o].index for o in obj])
        extinct_here = np.array([materials[o].extinct for o in obj])
        from_index = np.where(entering, medium[:, 0], index_here)
        to_index = np.where(entering, index_here, 1.0)
        cos1 = -np.sum(direction * facing, axis=-1)
        for number, item in enumerate(materials):
            mine = obj == number
            local = illuminate(points[mine], facing[mine], -direction[mine], item, scene.lights,
                               scene.ambient, options.specular, options.power,
                               visibility=[v[mine] if item.shadowed else np.ones_like(v[mine])
                                           for v in seen],
                               model=options.model, fresnel_model=options.fresnel)
            np.add.at(colour, pixel[mine], weight[mine] * local)
            reflectivity[mine] = item.reflect * np.asarray(item.specular)
            if item.transp > 1e-5:
                intensity[mine] = item.transp * np.asarray(item.body)
            if options.model == "physical" and mine.any():   # Fr mirrored, 1 - Fr through
                glass = item.transp > 1e-5
                n, k = item.complex_index()
                if glass:   # the ratio of the indices either side, per ray
                    n, k = np.repeat((to_index / from_index)[mine, None], 3, axis=1), (0.0,) * 3
                share_reflected = fresnel(cos1[mine], n, k, options.fresnel)
                reflectivity[mine] = share_reflected if (glass or item.reflect > 1e-5) else 0.0
                intensity[mine] *= 1.0 - share_reflected
        if depth + 1 >= options.maxdepth:
            continue
        cutoff = np.asarray(options.cutoff)
        transmit = (intensity * share > cutoff).any(axis=-1) & (intensity > 0).any(axis=-1)
        kn = from_index / to_index
        cos2 = 1 - kn * kn * (1 - cos1 * cos1)
        total = transmit & (cos2 < 0)
        reflectivity[total] += intensity[total]
        bend = transmit & (cos2 >= 0)
        if bend.any():
            bent = (kn[bend, None] * direction[bend] + (kn[bend] * cos1[bend]
                    - np.sqrt(cos2[bend]))[:, None] * facing[bend])
            new_medium = np.where(entering[bend, None],
                                  np.column_stack([index_here, extinct_here])[bend], 1.0)
            batches.append((pixel[bend],
                            points[bend] - facing[bend] * offset_at(points[bend])[:, None], bent,
                            weight[bend] * intensity[bend], share[bend] * intensity[bend],
                            depth + 1, new_medium))
        mirror = (reflectivity > 1e-5).any(axis=-1) & (reflectivity * share > cutoff).any(
            axis=-1)
        if mirror.any():
            mirrored = direction - 2 * np.sum(direction * facing, axis=-1,
                                              keepdims=True) * facing
            batches.append((pixel[mirror], points[mirror]
                            + facing[mirror] * offset_at(points[mirror])[:, None],
                            mirrored[mirror], weight[mirror] * reflectivity[mirror],
                            share[mirror] * reflectivity[mirror], depth + 1, medium[mirror]))
    labels = labels.reshape(height, width)
    return to_pixels(colour.reshape(height, width, 3)), same_within(labels)



MIRROR = Material(ambient=(0.05, 0.05, 0.08), diffuse=(0.2, 0.25, 0.5),
                  specular=(0.8, 0.8, 0.9), specpow=40.0, reflect=0.6)


def mirror_scene(maxdepth: int = 3) -> Scene:
    from dataclasses import replace

    scene = ball_on_floor(LIGHTS, floor=replace(FLOOR, specular=(0.5, 0.5, 0.5), reflect=0.4))
    scene.objects.append(Object(icosphere(2, 0.5, (1.3, -0.4, 0.5)), MIRROR))
    scene.objects[0] = Object(scene.objects[0].mesh, replace(BALL, reflect=0.3))
    scene.background = (0.2, 0.3, 0.5)
    scene.options = replace(scene.options, maxdepth=maxdepth)
    return scene


@pytest.mark.parametrize("maxdepth", [1, 3])
def test_reflections_match_the_numpy_ray_tracer(renderer, maxdepth):
    scene = mirror_scene(maxdepth)
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = tree_reference(scene)
    assert keep.sum() > 1500
    difference = np.abs(traced - expected.astype(int))[keep]
    assert difference.max() <= 1, (difference.max(), (difference > 1).sum())
    # the reflections are there: the trace differs from shadows alone
    unreflected = renderer.render(scene, mode="trace", maxdepth=0)[..., :3].astype(int)
    assert (np.abs(traced - unreflected)[keep].max(axis=-1) > 10).sum() > 300


def test_reflections_match_rayshades_own_picture(renderer):
    """tests/rayshade/mirror.png: Rayshade 4.0's picture of mirror.ray, a reflective floor and
    boxes reflecting each other to its default depth of 5. Every pixel within a level but
    where a reflected ray grazes an edge (a pixel or two)."""
    import os
    from dataclasses import replace

    import imageio.v3 as iio

    from wgshade.formats.rayfile import load_scene

    folder = RAYSHADE
    scene = load_scene(os.path.join(folder, "mirror.ray"), mode="trace")
    assert scene.options.maxdepth == 5
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    traced = renderer.render(replace(scene, camera=camera), mode="trace")[..., :3].astype(int)
    rayshade = iio.imread(os.path.join(folder, "mirror.png")).astype(int)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert (off > 1).sum() <= 3, (off > 1).sum()
    shadows_only = renderer.render(replace(scene, camera=camera), mode="trace", maxdepth=0)
    assert (np.abs(shadows_only[..., :3].astype(int) - rayshade).max(axis=-1) > 10).sum() > 500


GLASS = Material(ambient=(0.02, 0.02, 0.02), diffuse=(0.05, 0.05, 0.05),
                 specular=(0.8, 0.8, 0.8), specpow=80.0, reflect=0.1, transp=0.85, index=1.5)
TINTED = Material(ambient=(0.02, 0.02, 0.02), diffuse=(0.05, 0.05, 0.05),
                  specular=(0.6, 0.6, 0.6), specpow=40.0, transp=0.9, index=1.3,
                  body=(0.6, 0.9, 0.7), extinct=0.6)


@pytest.mark.parametrize("fresnel_model", ["exact", "schlick"])
def test_physical_trace_weighs_mirrors_and_glass_by_fresnel(renderer, fresnel_model):
    """In the physical model a mirror reflects, and glass reflects and transmits, the shares
    Fresnel gives at each hit (the numpy tree with the same rules)."""
    from dataclasses import replace

    scene = mirror_scene(maxdepth=3)
    scene.objects[2] = Object(scene.objects[2].mesh, replace(
        MIRROR, roughness=0.2, conductor=((0.44, 0.53, 1.1), (3.7, 2.8, 1.8))))
    scene.objects.append(Object(icosphere(2, 0.45, (-1.2, -0.8, 0.45)), Material(
        ambient=(0.0, 0.0, 0.0), diffuse=(0.05, 0.05, 0.05), transp=0.9, index=1.5,
        roughness=0.1)))
    scene.options = replace(scene.options, model="physical", fresnel=fresnel_model)
    image = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = tree_reference(scene)
    difference = np.abs(image - expected.astype(int))[keep]
    assert keep.sum() > 1500 and difference.max() <= 1, difference.max()
    empirical = renderer.render(scene, mode="trace", model="empirical")[..., :3].astype(int)
    assert np.abs(empirical - image)[keep].max() > 20


def test_refraction_through_glass_matches_the_numpy_ray_tracer(renderer):
    """A glass sphere and a tinted one in front of an opaque ball on a floor: refracted views
    (Snell's law in and out, total internal reflection), extinction inside, the shadows they
    let through, to Rayshade's default depth."""
    from dataclasses import replace

    scene = ball_on_floor(LIGHTS)
    scene.objects[0] = Object(scene.objects[0].mesh, BALL)
    scene.objects += [Object(icosphere(2, 0.7, (-0.6, -1.6, 0.75)), GLASS),
                      Object(icosphere(2, 0.5, (1.2, -1.2, 0.55)), TINTED)]
    scene.background = (0.2, 0.3, 0.5)
    scene.options = replace(scene.options, maxdepth=5)
    traced = renderer.render(scene, mode="trace")[..., :3].astype(int)
    expected, keep = tree_reference(scene)
    assert keep.sum() > 1500
    off = np.abs(traced - expected.astype(int)).max(axis=-1)
    assert off[keep].max() <= 1, (off[keep].max(), (off[keep] > 1).sum())
    # the glass shows what lies behind it, bent: unlike a scene with opaque spheres there
    opaque = replace(scene, objects=scene.objects[:2] + [
        Object(obj.mesh, replace(obj.material, transp=0.0)) for obj in scene.objects[2:]])
    solid = renderer.render(opaque, mode="trace")[..., :3].astype(int)
    assert (np.abs(traced - solid).max(axis=-1)[keep] > 20).sum() > 200


def test_glass_matches_rayshades_own_picture(renderer):
    """tests/rayshade/glass.png: Rayshade 4.0's picture of glass.ray, a glass block and a
    tinted slab (extinct) before boxes on a floor. Within a level but along edges that the
    rays bent by the glass graze (under 1% of the picture)."""
    import os
    from dataclasses import replace

    import imageio.v3 as iio

    from wgshade.formats.rayfile import load_scene

    folder = RAYSHADE
    scene = load_scene(os.path.join(folder, "glass.ray"), mode="trace")
    assert scene.objects[3].material.transp == 0.85 and scene.objects[4].material.extinct == 0.7
    width, height = scene.camera.width, scene.camera.height
    camera = replace(scene.camera, principal=((width - 1) / 2 + 1, (height - 1) / 2 + 1))
    traced = renderer.render(replace(scene, camera=camera), mode="trace")[..., :3].astype(int)
    rayshade = iio.imread(os.path.join(folder, "glass.png")).astype(int)
    off = np.abs(traced - rayshade).max(axis=-1)
    assert (off > 1).mean() < 0.01 and off.max() <= 25, ((off > 1).sum(), off.max())
    opaque = replace(scene, objects=[replace(obj, material=replace(obj.material, transp=0.0))
                                     for obj in scene.objects])
    solid = renderer.render(replace(opaque, camera=camera), mode="trace")[..., :3].astype(int)
    assert (np.abs(solid - rayshade).max(axis=-1) > 10).sum() > 300


def test_samples_average_sub_pixel_pictures(renderer):
    """samples N: the mean of N x N pictures, each sampled off the pixels' centres. Without
    jitter, for N = 2, the four quarter-pixel offsets; with jitter the same every time."""
    from dataclasses import replace

    scene = ball_on_floor(LIGHTS, size=64)
    width, height = scene.camera.width, scene.camera.height
    total = np.zeros((height, width, 4))
    for dx in (-0.25, 0.25):
        for dy in (-0.25, 0.25):
            camera = replace(scene.camera,
                             principal=((width - 1) / 2 - dx, (height - 1) / 2 - dy))
            total += renderer.render(replace(scene, camera=camera), mode="trace")
    sampled = renderer.render(scene, mode="trace", samples=2, jitter=False)
    np.testing.assert_array_equal(sampled, np.floor(total / 4 + 0.5).astype(np.uint8))
    jittered = renderer.render(scene, mode="trace", samples=2)
    np.testing.assert_array_equal(jittered, renderer.render(scene, mode="trace", samples=2))
    assert not np.array_equal(jittered, sampled)
    plain = renderer.render(scene, mode="trace")
    # edges soften: values between the two sides appear along the ball's outline
    assert len(np.unique(jittered[..., 0])) > len(np.unique(plain[..., 0]))
    outputs = renderer.render(scene, mode="trace", samples=2, outputs=("colour", "object"))
    np.testing.assert_array_equal(outputs["colour"], jittered)
    np.testing.assert_array_equal(outputs["object"],
                                  renderer.render(scene, outputs=("object",))["object"])


def test_sample_and_ray_tree_statements_and_flags(tmp_path):
    import imageio.v3 as iio
    from commands import run

    from wgshade.formats.rayfile import parse_scene

    scene = parse_scene("sample 3 nojitter\nmaxdepth 2\nsphere 1 0 0 0")
    assert scene.options.samples == 3 and not scene.options.jitter
    assert scene.options.maxdepth == 2
    path = tmp_path / "s.ray"
    path.write_text("shading trace\nscreen 48 32\neyep 0 -5 1\nsurface m diffuse 0.5 0.5 0.5 "
                    "specular 0.8 0.8 0.8 reflect 0.5\nsphere m 1 0 0 0\nsphere m 0.5 1.5 -1 0\n")
    plain, sampled, shallow = (tmp_path / name for name in ("a.png", "b.png", "c.png"))
    for output, flags in ((plain, []), (sampled, ["--samples", "2"]),
                          (shallow, ["--maxdepth", "0"])):
        result = run("render", str(path), "-o", str(output), *flags)
        assert result.returncode == 0, result.stderr
    a, b, c = (iio.imread(p).astype(int) for p in (plain, sampled, shallow))
    assert np.abs(a - b).max() > 10 and np.abs(a - c).max() > 10


def test_compare_takes_modes_with_commas(tmp_path):
    import imageio.v3 as iio
    from commands import run

    path = tmp_path / "s.ray"
    path.write_text("screen 40 30\neyep 0 -5 1\nsphere 1 0 0 0\nsphere 0.5 1.5 -1 0\n")
    for modes in (["phong,trace"], ["phong", "trace"]):
        output = tmp_path / f"{len(modes)}.png"
        result = run("compare", str(path), "-o", str(output), "--modes", *modes)
        assert result.returncode == 0, result.stderr
    np.testing.assert_array_equal(iio.imread(tmp_path / "1.png"), iio.imread(tmp_path / "2.png"))
    assert iio.imread(tmp_path / "1.png").shape[1] > 80   # two panels


# ----- llvmpipe's loop limit

def split_lights(scene: Scene, parts: int) -> Scene:
    """The scene with each light split into `parts` lights at the same place, each with
    1/parts of its colour: by the model's sum, the same picture."""
    from dataclasses import replace

    lights = [replace(light, colour=tuple(c / parts for c in light.colour))
              for light in scene.lights for _ in range(parts)]
    return replace(scene, lights=lights)


def test_many_lights_down_a_ray_tree_are_all_lit(renderer, monkeypatch):
    """llvmpipe cuts an invocation's loops short after 65,535 steps in all: 128 lights'
    shadow rays from each hit of a mirror chain ran past it and lost light without a word. The
    renderer now lights such a picture a group of lights a pass, and it matches the numpy ray
    tracer's picture of the two lights they were split from."""
    import warnings

    from wgshade.renderer import Renderer
    from wgshade.trace import light_groups

    scene = mirror_scene(maxdepth=3)
    for obj in scene.objects[:1] + scene.objects[2:]:   # larger hierarchies: longer walks
        obj.mesh = icosphere(4, 0.8 if obj is scene.objects[0] else 0.5,
                             tuple(obj.mesh.vertices.mean(axis=0)))
    many = split_lights(scene, 64)   # each of its two lights as 64
    expected, keep = tree_reference(scene)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        traced = renderer.render(many, mode="trace")[..., :3].astype(int)
    difference = np.abs(traced - expected.astype(int))[keep]
    assert keep.sum() > 1500 and difference.max() <= 1, (difference.max(),
                                                         (difference > 1).sum())
    assert renderer.geometry(many).light_groups[128] > 1
    # in one pass, as before, the same picture loses light, and now says so
    monkeypatch.setattr(light_groups, "MAX_LIGHT_GROUPS", 1)
    with pytest.warns(SceneWarning, match="loop steps"):
        one_pass = Renderer(renderer.device)
        cut_short = one_pass.render(many, mode="trace")[..., :3]
    lost = np.abs(cut_short.astype(int) - traced).max(axis=-1)
    # (a few pixels: the leaner the walk, the fewer its loops cut short)
    assert (lost > 1).sum() >= 3, (lost > 1).sum()
