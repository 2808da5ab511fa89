"""What a frame's output pass writes and how it comes back: only the covered runs of rows lit
(covered_runs.wgsl), and frames read back without a copy (wgshade/gpu/readback.py): every picture
and id array a frame returns is its own, keeps its pixels however many frames follow, may be
written to, and frees its buffer for later frames once nobody holds it."""

from __future__ import annotations

import gc
from dataclasses import replace

import numpy as np
import pytest
from reference import raycast, same_within

from scenes import assert_matches, expected_intensity, sphere_scene
from wgshade.geometry.primitives import icosphere
from wgshade.gpu import shaders
from wgshade.gpu.geometry import Draw
from wgshade.gpu.uniforms import depth_range, drawn_rectangle
from wgshade.model.illumination import to_pixels
from wgshade.renderer import Renderer
from wgshade.scene.lights import Light
from wgshade.scene.objects import Mesh

SIZE = 48


def lit_from(x: float):
    """The sphere with its light and the eye moved by x (the wire frame sees the eye)."""
    scene = sphere_scene([Light.point((x, -4.0, 3.0))], size=SIZE)
    return replace(scene, camera=replace(scene.camera, eye=(0.2 * x, -4.0, 1.0)))


@pytest.fixture()
def renderer() -> Renderer:   # its own, so that its buffers count only these frames
    return Renderer()


@pytest.mark.parametrize("mode", ["phong", "gouraud", "flat", "wireframe", "trace"])
def test_kept_pictures_are_their_own_and_unchanged_by_later_frames(renderer, mode):
    first = renderer.render(lit_from(-3.0), mode=mode)
    kept = first.copy()
    corner = first[:SIZE // 2, :SIZE // 2]   # a view, held without the array it came from
    kept_corner = corner.copy()
    del first
    gc.collect()
    later = [renderer.render(lit_from(x), mode=mode) for x in (3.0, 0.5, 2.0)]
    assert not np.array_equal(later[0][..., :3], kept[..., :3])   # the light and eye moved
    assert np.array_equal(corner, kept_corner)
    assert not any(np.shares_memory(corner, picture) for picture in later)
    assert not np.shares_memory(later[0], later[1])


def test_pictures_may_be_written_and_the_next_frame_is_drawn_afresh(renderer):
    scene = lit_from(-3.0)
    picture = renderer.render(scene)
    expected = picture.copy()
    picture[...] = 7
    del picture
    gc.collect()
    again = renderer.render(scene)   # most likely in the very buffer just written over
    assert np.array_equal(again, expected)


def test_dropped_pictures_give_their_buffer_to_the_next_frame(renderer):
    for x in np.linspace(-3.0, 3.0, 8):
        renderer.render(lit_from(float(x)))
        gc.collect()
    pool = renderer._targets_for(SIZE, SIZE).pixel_pool
    assert pool.made == 1
    held = [renderer.render(lit_from(float(x))) for x in (-1.0, 1.0, 2.0)]
    assert pool.made == 3   # the one free buffer, then one more for each picture held
    assert len({picture.ctypes.data for picture in held}) == 3


def test_kept_ids_and_depth_stay_as_they_were(renderer):
    outputs = ("colour", "depth", "object", "face")
    scene = lit_from(-3.0)
    first = renderer.render(scene, outputs=outputs)
    kept = {name: array.copy() for name, array in first.items()}
    moved = replace(scene, camera=replace(scene.camera, eye=(1.5, -4.0, 1.0)))
    second = renderer.render(moved, outputs=outputs)
    assert not np.array_equal(second["face"], kept["face"])   # the eye moved
    for name in outputs:
        assert np.array_equal(first[name], kept[name]), name
    assert not np.shares_memory(first["face"], second["face"])


def test_tiled_pictures_are_copied_together(renderer):
    scene = lit_from(-3.0)
    whole = renderer.render(scene)
    tiled = Renderer(device=renderer.device, tile_side=16).render(scene)
    assert np.array_equal(whole, tiled)


@pytest.mark.parametrize("mode,normalise", [("phong", "saturate"), ("trace", "saturate"),
                                            ("phong", "frame"), ("phong", "sequence")])
@pytest.mark.parametrize("tile_side,width,height,centre", [
    (4096, 150, 70, (1.05, 0.0, 0.35)), (40, 150, 70, (1.05, 0.0, 0.35)),
    (4096, 151, 71, (1.15, 0.0, -0.5))])
def test_only_covered_runs_are_lit_and_the_rest_is_background(mode, normalise, tile_side,
                                                              width, height, centre):
    """Deferred lighting lights the runs of 64 pixels of a row that something covers
    (covered_runs.wgsl) and paints the rest: a small ball at the end of rows 150 pixels long
    (their last run 22 pixels), the picture's other runs all background, in one tile and in
    tiles of 40 (runs cut by the tiles' edges), those outside the screen rectangle round the
    ball painted without their depths read; lit straight into the pixels, or into the lit
    colours where frame normalisation (and a sequence of one frame) finds its peak. The
    runs are found two rows at a time: with an odd width and height (151 x 71) the ball
    covers the last row and the last column, which have none beside them."""
    ball = icosphere(3)
    shifted = Mesh(ball.vertices * 0.35 + centre, ball.faces, ball.normals)
    base = sphere_scene(size=150)
    scene = replace(base, objects=[replace(base.objects[0], mesh=shifted)],
                    lights=[Light.point((0.5, -4.0, 1.5))],   # beside the eye: no terminator
                    background=(0.0, 1.0, 0.0),   # (which the lit ball never is: its red > 0)
                    camera=replace(base.camera, width=width, height=height),
                    options=replace(base.options, mode=mode, normalise=normalise))
    renderer = Renderer(tile_side=tile_side)
    image = renderer.render(scene)
    # Exactly the pixels the rasteriser covered are lit: no covered pixel is left in a run
    # painted as background, however few of its run's pixels are covered.
    with_depth = renderer.render(scene, outputs=["colour", "depth"])
    assert np.array_equal(with_depth["colour"], image)
    background = (image[..., :3] == to_pixels(np.array(scene.background))).all(axis=-1)
    assert np.array_equal(background, ~np.isfinite(with_depth["depth"]))
    hits = raycast(scene.camera, shifted.vertices, shifted.faces)
    drawn = hits.face >= 0
    assert 0.01 < drawn.mean() < 0.2 and drawn[:, -(width % 64):].any()
    assert drawn[-1, -1] or height % 2 == 0
    padded = np.pad(drawn, 1)
    near = np.zeros_like(drawn)
    for dy in range(3):
        for dx in range(3):
            near |= padded[dy:dy + drawn.shape[0], dx:dx + drawn.shape[1]]
    assert (image[~near][:, :3] == to_pixels(np.array(scene.background))).all()
    interior = same_within(drawn) & drawn
    intensity = expected_intensity(scene, hits, "phong")
    if normalise != "saturate":   # divided by the largest channel drawn
        intensity = intensity / intensity[drawn].max()
    assert_matches(image, to_pixels(intensity), interior)


@pytest.mark.parametrize("normalise", ["saturate", "frame"])
def test_rows_of_whole_quads_are_written_four_pixels_at_a_time_to_the_same_picture(
        renderer, normalise):
    """Where a tile's width is a multiple of 4, the passes over the covered runs that light
    nothing paint the background and encode the lit colours a quad at a time
    (pixel_quads.wgsl): the very pixels that the passes writing one at a time leave
    (pixel_words.wgsl), background and lit runs alike."""
    scene = replace(sphere_scene(size=96), background=(0.2, 0.4, 0.6),
                    options=replace(sphere_scene().options, normalise=normalise))
    by_quads = renderer.render(scene)
    by_words = Renderer(device=renderer.device)
    output = by_words.pipelines.output
    by_words.pipelines.output = lambda *args, quads=False, **named: output(*args, **named)
    by_pixels = by_words.render(scene)
    assert np.array_equal(by_quads, by_pixels)
    assert (by_quads[0, :, :3] == to_pixels(np.array(scene.background))).all()


@pytest.mark.parametrize("normalise", ["saturate", "frame"])
def test_a_lighting_pipeline_used_again_lights_four_pixels_an_invocation_alike(renderer,
                                                                                normalise):
    """A frame's lighting pipeline lights a pixel an invocation; asked for again (the next
    frame), it is made to light 4 (shaders.REPEATED_LIGHTING_PIXELS): the same picture, bit
    for bit."""
    scene = replace(sphere_scene(size=96), background=(0.2, 0.4, 0.6),
                    options=replace(sphere_scene().options, normalise=normalise))
    first = renderer.render(scene).copy()
    second = renderer.render(scene)
    built = [key[-1] for key in renderer.pipelines._output
             if key[0] in shaders.LIGHTING_RUNS]
    assert built == [1, shaders.REPEATED_LIGHTING_PIXELS]
    assert np.array_equal(first, second)


def test_the_drawn_rectangle_holds_every_point_of_the_objects_bounds():
    """Runs outside the screen rectangle round the objects' bounds are painted without their
    depths read (frame.drawn): every point of the boxes projects inside it (Camera.project,
    random points, whole image and tiles), and a box reaching behind the eye gives the whole
    tile."""
    rng = np.random.default_rng(7)
    camera = sphere_scene(size=150).camera
    camera = replace(camera, width=150, height=70)
    boxes = [(np.array([0.7, -0.3, 0.0]), np.array([1.4, 0.4, 0.7])),
             (np.array([-1.2, -0.2, -0.9]), np.array([-0.8, 0.1, -0.6]))]
    draws = [Draw(0, 1, k, True, low, high) for k, (low, high) in enumerate(boxes)]
    near, far = depth_range(camera, draws)
    for window in ((0, 0, 150, 70), (40, 0, 40, 40), (120, 40, 30, 30)):
        x0, y0, x1, y1 = drawn_rectangle(camera, draws, near, far, window)
        points = np.concatenate([low + rng.random((2000, 3)) * (high - low)
                                 for low, high in boxes])
        pixels = camera.project(points) - window[:2]
        inside = ((pixels[:, 0] >= 0) & (pixels[:, 0] < window[2])
                  & (pixels[:, 1] >= 0) & (pixels[:, 1] < window[3]))
        assert np.all((pixels[inside, 0] >= x0) & (pixels[inside, 0] < x1)
                      & (pixels[inside, 1] >= y0) & (pixels[inside, 1] < y1))
    x0, y0, x1, y1 = drawn_rectangle(camera, draws[:1], near, far, (0, 0, 150, 70))
    assert (x1 - x0) * (y1 - y0) < 0.5 * 150 * 70   # (one box leaves most of it out)
    behind = [Draw(0, 1, 0, True, np.asarray(camera.eye) - 1.0, np.asarray(camera.eye) + 1.0)]
    assert drawn_rectangle(camera, behind, *depth_range(camera, behind),
                           (0, 0, 150, 70)) == (0, 0, 150, 70)


@pytest.mark.parametrize("normalise", ["saturate", "frame"])
def test_devices_whose_storage_cannot_be_mapped_read_back_alike(renderer, normalise):
    """Where storage buffers cannot be mapped (most real GPUs), the output pass writes a
    buffer of its own, copied into the lent one: the same pictures, ids and depths."""
    outputs = ("colour", "depth", "object", "face")
    scene = lit_from(-2.0)
    copied = Renderer(device=replace(renderer.device, mappable_storage=False))
    through_copies = copied.render(scene, outputs=outputs, normalise=normalise)
    mapped = renderer.render(scene, outputs=outputs, normalise=normalise)
    for name in outputs:
        assert np.array_equal(through_copies[name], mapped[name]), name
    assert copied._targets_for(SIZE, SIZE).pixels is not None   # its own storage buffer
