"""The Renderer: owns the device, the uploaded scenes, the pipelines and the frame targets, and
runs each frame's passes as wgshade.plan lays them out. It does no pass's work itself."""

from __future__ import annotations

import math
import threading
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from wgshade.gpu.context import GpuContext
from wgshade.gpu.device import Device, DeviceError, get_device
from wgshade.gpu.geometry import SceneGeometry
from wgshade.gpu.kept import KeptByIdentity
from wgshade.gpu.passes import Tile, TilePlan
from wgshade.gpu.uniforms import FrameUniforms, depth_range, output_uniform, write_scene_data
from wgshade.output import attributes as attribute_outputs
from wgshade.output.targets import FrameTargets
from wgshade.plan import DeviceLimits, frame_windows, plan_frame, plan_tile, tile_windows
from wgshade.radiosity.drawn import RadiositySolutions, warn_of_radiosity
from wgshade.radiosity.elements import Solution
from wgshade.scene.errors import InputError, SceneWarning, check_size
from wgshade.scene.objects import Scene
from wgshade.scene.options import RenderOptions
from wgshade.scene.textures import has_gloss
from wgshade.trace.light_groups import within_loop_limit
from wgshade.trace.queries import RayHits, cast_rays
from wgshade.trace.scene import triangles_mapped_uv

LARGEST_TILE_SIDE = 4096

# The samples' jitter comes from this seed: the same in every frame, so nothing flickers.
SAMPLE_SEED = 20261216
LENS_SEED = SAMPLE_SEED + 1   # (the lens's jitter apart from the pixel's, as Rayshade's)


def sample_offsets(samples: int, jitter: bool, seed: int = SAMPLE_SEED
                   ) -> list[tuple[float, float]]:
    """Offsets from a pixel's centre (in pixels, -0.5 to 0.5) of samples x samples stratified
    samples, row by row: each cell's centre, or a point drawn in it from a fixed seed."""
    cells = (np.arange(samples) + 0.5) / samples - 0.5
    grid = [(float(x), float(y)) for y in cells for x in cells]
    if not jitter:
        return grid
    spread = np.random.default_rng(seed).uniform(-0.5, 0.5, (len(grid), 2)) / samples
    return [(x + float(a), y + float(b)) for (x, y), (a, b) in zip(grid, spread)]


@dataclass
class Renderer:
    """Renders Scenes on one device; the geometry of a scene is uploaded once.

    A second frame of the same scene with moved lights, eye or materials rewrites only the
    small uniform buffers. Geometry is keyed by the Mesh objects themselves:
    give a changed mesh as a new Mesh.
    """

    device: Device = field(default_factory=get_device)
    tile_side: int = LARGEST_TILE_SIDE

    def __post_init__(self) -> None:
        with self.device.lock:
            self.context = GpuContext(self.device)
        # the scene being animated is the one worth keeping
        self._geometry: KeptByIdentity[SceneGeometry] = KeptByIdentity()
        self._targets: dict[tuple[int, int], FrameTargets] = {}
        self._frame_uniforms = FrameUniforms()
        self._radiosity = RadiositySolutions()

    @property
    def pipelines(self) -> Any:
        return self.context.pipelines

    def geometry(self, scene: Scene) -> SceneGeometry:
        """The scene's meshes on the device, uploaded on first use."""
        culls = tuple(-1 if obj.cull is None else int(obj.cull) for obj in scene.objects)
        return self._geometry.get([obj.mesh for obj in scene.objects], culls,
                                  lambda: SceneGeometry.upload(self.context, scene))

    def _targets_for(self, width: int, height: int) -> FrameTargets:
        targets = self._targets.get((width, height))
        if targets is None:
            targets = FrameTargets.create(self.context, width, height)
            self._targets = {(width, height): targets}
        return targets

    def _limits(self) -> DeviceLimits:
        return DeviceLimits(min(self.tile_side, self.device.max_texture_side),
                            self.device.max_storage_bytes)

    def tiles(self, width: int, height: int, bytes_per_pixel: int = 4
              ) -> list[tuple[int, int, int, int]]:
        """(x, y, w, h) windows that cover the picture, each within the device's limits for
        buffers of `bytes_per_pixel`."""
        return tile_windows(width, height, self._limits(), bytes_per_pixel)

    def render(self, scene: Scene, options: RenderOptions | None = None,
               size: tuple[int, int] | None = None, outputs: Sequence[str] | None = None,
               peak: float | None = None, **overrides: Any) -> Any:
        """The scene as an (H, W, 4) uint8 array; row 0 is the top of the picture.

        `options` (default scene.options) with any keyword `overrides`, e.g. mode="flat".
        `outputs` (names from attributes.OUTPUTS) returns a dict of those arrays instead:
        "colour" the picture, "depth" (H, W) float32 distances along the view axis (+inf
        where nothing is drawn), "normal" (H, W, 3) float32 unit world-space normals as
        shaded, turned to the viewer (0 where nothing is drawn), "object" (H, W) int32 index
        into scene.objects and "face" the face's index in its mesh (-1 where nothing is
        drawn), "position" (H, W, 3) float64 world points (NaN where nothing is drawn).
        With normalise="sequence", `peak` is the sequence's (see sequence_peak).
        """
        return next(self.frames([scene], options, size, outputs, peak, **overrides))

    def sequence_peak(self, scenes: Sequence[Scene], options: RenderOptions | None = None,
                      **overrides: Any) -> float:
        """The largest linear channel over all the scenes' pictures: the divisor that
        normalise="sequence" gives them. The largest of the peaks of parts of a sequence is
        the peak of the whole, so parts may be reduced apart (on several workers)."""
        options = options if options is not None else scenes[0].options
        # (reduced as normalise="sequence" reduces, whatever the options' own normalisation)
        options = replace(options, **{**overrides, "normalise": "sequence"})
        scenes = self._radiosity.drawn(self.device, scenes, options)
        with self.device.lock:
            within_loop_limit(self.context, self.geometry, scenes, options,
                              lambda: self._reduce_peak(scenes, options))
            return float(self.context.read_words(self.context.peak)[:1].view(np.float32)[0])

    def cast_rays(self, scene: Scene, origins: np.ndarray, directions: np.ndarray,
                  reach: float | np.ndarray = math.inf, any_hit: bool = False) -> RayHits:
        """Rays cast into the scene on the device, through the trace mode's hierarchies (CSG
        solids as the trace mode sees them): for each ray (origins and directions (N, 3),
        world coordinates; directions need not be unit) its nearest hit before `reach` (a
        distance, one or per ray): distance (inf where none), object and face (-1 where
        none). With `any_hit`, only whether anything lies on it before its reach (`hit`),
        which is cheaper."""
        return cast_rays(self.context, self.geometry, scene, origins, directions, reach, any_hit)

    def radiosity(self, scene: Scene, options: RenderOptions | None = None,
                  progress: Any = None) -> Solution:
        """The scene's radiosity solution with the options' patch size and residual, kept
        for the scene's geometry, materials and lights: frames that move only the eye (or
        change the mode) reuse it."""
        options = options if options is not None else scene.options
        return self._radiosity.solution(self.device, scene, options, progress)

    def frames(self, scenes: Sequence[Scene], options: RenderOptions | None = None,
               size: tuple[int, int] | None = None, outputs: Sequence[str] | None = None,
               peak: float | None = None, **overrides: Any) -> Iterator[Any]:
        """Each scene's picture in turn (or with `outputs`, as `render` says, its dict of
        arrays), on this one device (meshes uploaded once).

        With normalise="sequence" every frame is first rendered to linear colour to find the
        largest value over the whole sequence, then rendered again and divided by it: one
        divisor for all frames, so nothing pulses as the lights move; a `peak` given (from
        sequence_peak of the whole sequence) skips that first pass.
        """
        if not scenes:
            return
        options = options if options is not None else scenes[0].options
        if overrides:
            options = replace(options, **overrides)
        asked = None if outputs is None else attribute_outputs.checked_outputs(outputs,
                                                                               options.mode)
        if asked and {"object", "face"} & set(asked) and not self.device.primitive_index:
            raise DeviceError("this Vulkan device does not number primitives (WebGPU's "
                              "primitive-index feature): the object and face outputs need it")
        if not scenes[0].lights and scenes[0].objects and options.mode != "wireframe" \
                and not options.radiosity and (asked is None or "colour" in asked):
            warnings.warn("the scene has no light: only the ambient term shows (add lights, or "
                          "frame it with wgshade.frame(), which adds the default ones)",
                          SceneWarning, stacklevel=3)
        warn_of_radiosity(scenes[0], options)
        if options.mode in ("flat", "gouraud", "phong") and triangles_mapped_uv(scenes[0]):
            warnings.warn("map uv on triangles and meshes is drawn in the trace mode only: the "
                          f"{options.mode} mode gives them (u, v) = (0, 0)", SceneWarning,
                          stacklevel=3)
        if peak is not None and not (math.isfinite(peak) and peak >= 0.0):
            raise InputError(f"peak must be a finite number of at least 0 (a sequence_peak), "
                             f"got {peak!r}")
        if size is not None:
            check_size(*size)
            scenes = [replace(scene, camera=scene.camera.with_size(*size)) for scene in scenes]
        scenes = self._radiosity.drawn(self.device, scenes, options)
        if options.normalise == "sequence" and peak is None and len(scenes) == 1:
            options = replace(options, normalise="frame")   # its own peak: one pass, not two
        try:
            peak_words = None
            if options.normalise == "sequence" and (asked is None or "colour" in asked):
                if peak is None:
                    peak = self.sequence_peak(scenes, options)
                peak_words = np.zeros(4, np.uint32)
                peak_words[:1] = np.array([peak], np.float32).view(np.uint32)
            for scene in scenes:
                # Each frame holds the device alone; between frames others may draw, so the
                # sequence's peak is written back before each of its frames.
                with self.device.lock:
                    if peak_words is not None:
                        self.device.queue.write_buffer(self.context.peak, 0, peak_words)
                    frame = self._render_frame(scene, options, asked)
                yield frame
        except self.context.wgpu.GPUError as error:
            if "lost" in str(error):
                raise DeviceError("the Vulkan device was lost; make a new Renderer (with "
                                  "wgshade.gpu.device.create_device()) to go on") from None
            raise

    def _sampled_frame(self, scene: Scene, options: RenderOptions,
                       outputs: tuple[str, ...] | None) -> Any:
        """The picture as the mean of samples x samples pictures, each drawn with the camera
        moved by a sub-pixel offset (sample_offsets); other outputs from the pixel centres.
        In the trace mode, with an aperture or soft lights, or in any mode with a gloss texture,
        the k-th sample's point of the unit square (its k-th cell, at a point jittered apart,
        as Rayshade's sample number) is where its rays leave the lens, its shadow rays aim on
        extended lights, its area lights' cells put their lights and gloss moves normals."""
        single = replace(options, samples=1)
        total = None
        sampled = has_gloss(scene) or options.mode == "trace" and (
            scene.camera.aperture > 0.0 or any(light.radius > 0.0 or light.cell is not None
                                               for light in scene.lights))
        lenses = [(2.0 * x, 2.0 * y) for x, y in sample_offsets(
            options.samples, options.jitter, LENS_SEED)] if sampled \
            else [(0.0, 0.0)] * options.samples ** 2
        for (dx, dy), lens in zip(sample_offsets(options.samples, options.jitter), lenses):
            cx, cy = scene.camera.principal or ((scene.camera.width - 1) / 2.0,
                                                (scene.camera.height - 1) / 2.0)
            # moving the principal point by -s samples each pixel at its centre + s
            moved = replace(scene, camera=replace(scene.camera, principal=(cx - dx, cy - dy),
                                                  lens=lens),
                            lights=[light.at_sample(lens) for light in scene.lights])
            picture = self._render_frame(moved, single).astype(np.float64)
            total = picture if total is None else total + picture
        assert total is not None
        image = np.floor(total / options.samples ** 2 + 0.5).astype(np.uint8)
        if outputs is None:
            return image
        rest = tuple(name for name in outputs if name != "colour")
        result = self._render_frame(scene, single, rest) if rest else {}
        return {name: image if name == "colour" else result[name] for name in outputs}

    def _reduce_peak(self, scenes: Sequence[Scene], options: RenderOptions) -> None:
        """The largest channel over every tile of every scene, left in the peak buffer."""
        first = True
        for scene in scenes:
            geometry = self.geometry(scene)
            write_scene_data(self.context, scene, geometry, options.power)
            for window in frame_windows(scene, options, geometry, self._limits()):
                self._encode_tile(scene, options, geometry, plan_tile(
                    scene, options, geometry, window, reset_peak=first, reduce=True,
                    to_pixels=False))
                first = False

    def _render_frame(self, scene: Scene, options: RenderOptions,
                      outputs: tuple[str, ...] | None = None) -> Any:
        """The picture, or with `outputs` the dict of the arrays asked for."""
        if options.samples > 1 and (outputs is None or "colour" in outputs):
            return self._sampled_frame(scene, options, outputs)
        return within_loop_limit(self.context, self.geometry, [scene], options,
                                 lambda: self._render_sample(scene, options, outputs))

    def _render_sample(self, scene: Scene, options: RenderOptions,
                       outputs: tuple[str, ...] | None) -> Any:
        """_render_frame()'s picture or arrays, from one sample a pixel."""
        width, height = scene.camera.width, scene.camera.height
        frame = plan_frame(scene, options, outputs, self.geometry(scene), self._limits())
        if frame.reduce_first:
            self._reduce_peak([scene], options)
        geometry = self.geometry(scene)
        write_scene_data(self.context, scene, geometry, options.power)
        kind = frame.attributes
        names = attribute_outputs.target_names(kind) if kind is not None else ()
        whole = len(frame.windows) == 1   # one tile: its buffers are lent, not copied
        image = np.empty((height, width, 4), np.uint8) if frame.colour and not whole else None
        shapes = {"depth": (height, width), "ids": (height, width, 2),
                  "normal": (height, width, 4)}
        attributes = {name: np.empty(shapes[name], np.int32 if name == "ids" else np.float32)
                      for name in names}   # (ids lent, where the record is, in one tile)
        near, far = depth_range(scene.camera, geometry.draws) if kind else (1.0, math.inf)

        def depth_to(raw: np.ndarray, out: np.ndarray) -> None:
            attribute_outputs.linear_depth(raw, scene.camera, near, far, out)

        for window in frame.windows:
            x, y, tile_width, tile_height = window
            targets = self._encode_tile(scene, options, geometry, plan_tile(
                scene, options, geometry, window, reset_peak=frame.reduce_in_place,
                reduce=frame.reduce_in_place, to_pixels=frame.colour, colour=frame.colour,
                attributes=kind))
            if frame.colour and whole:
                image = targets.read_tile(None)
            elif frame.colour:
                targets.read_tile(image[y:y + tile_height, x:x + tile_width])
            if kind is not None:
                targets.read_attributes(kind, attributes, window, depth_to, whole)
        if outputs is None:
            return image
        return attribute_outputs.frame_outputs(outputs, image, attributes, scene.camera)

    def _encode_tile(self, scene: Scene, options: RenderOptions, geometry: SceneGeometry,
                     plan: TilePlan) -> FrameTargets:
        """One submit: the tile's uniforms written, then each of its planned passes."""
        context = self.context
        width, height = plan.window[2], plan.window[3]
        targets = self._targets_for(width, height)
        context.write_uniform(context.frame_buffer,
                              self._frame_uniforms.get(scene, options, geometry, plan.window))
        targets.recorded_ids = False
        if plan.colour:
            context.write_uniform(context.output_buffer,
                                  output_uniform(scene, options, width, height))
            if plan.reset_peak:
                self.device.queue.write_buffer(context.peak, 0, np.zeros(4, np.uint32))
        encoder = self.device.device.create_command_encoder()
        tile = Tile(context, scene, options, geometry, targets, plan)
        for each in plan.passes:
            each.encode(encoder, tile)
        self.device.queue.submit([encoder.finish()])
        if plan.colour and not plan.to_pixels:   # bound, but nothing to read: free for the next
            targets.pixel_pool.put_back(targets.readback)
        return targets


_renderer: Renderer | None = None
_renderer_lock = threading.Lock()


def default_renderer() -> Renderer:
    """The process-wide Renderer that `render` uses. Threads may share it: their frames take
    turns on the device."""
    global _renderer
    with _renderer_lock:
        if _renderer is None:
            _renderer = Renderer()
        return _renderer
