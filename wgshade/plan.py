"""A frame planned without the device: its tiles, how its picture is normalised, and for each
tile the list of passes that encode it (wgshade.gpu.passes.Pass). A new way of making a frame is
a new pass and one line here."""

from __future__ import annotations

from dataclasses import dataclass

from wgshade.gpu.geometry import SceneGeometry
from wgshade.gpu.layout import PICKED_MATERIALS, SURFACE_FACE_LIMIT
from wgshade.gpu.passes import Pass, TilePlan, TracedLights
from wgshade.gpu.techniques import technique
from wgshade.gpu.uniforms import scene_model
from wgshade.output import attributes as attribute_outputs
from wgshade.output.output_pass import OutputPass
from wgshade.raster.attribute_pass import AttributeCopies, AttributePass
from wgshade.raster.colour_pass import ColourPass, scene_textured
from wgshade.scene.objects import Scene
from wgshade.scene.options import RenderOptions
from wgshade.scene.textures import may_transmit
from wgshade.trace.light_groups import groups_of

Window = tuple[int, int, int, int]


@dataclass(frozen=True)
class DeviceLimits:
    """What bounds a tile: the largest texture side (and the Renderer's own tile side), and
    the largest storage binding."""

    tile_side: int
    storage_bytes: int


def tile_windows(width: int, height: int, limits: DeviceLimits, bytes_per_pixel: int = 4
                 ) -> list[Window]:
    """(x, y, w, h) windows that cover the picture, each within the device's limits for
    buffers of `bytes_per_pixel`."""
    side = limits.tile_side
    while side * side * max(bytes_per_pixel, 4) > limits.storage_bytes:
        side //= 2
    return [(x, y, min(side, width - x), min(side, height - y))
            for y in range(0, height, side) for x in range(0, width, side)]


def frame_windows(scene: Scene, options: RenderOptions, geometry: SceneGeometry,
                  limits: DeviceLimits, bytes_per_pixel: int = 4) -> list[Window]:
    """The tiles of a frame whose outputs take `bytes_per_pixel`: the trace mode's sums of
    groups of lights take 16."""
    grouped = options.mode == "trace" and len(groups_of(geometry, scene)) > 1
    return tile_windows(scene.camera.width, scene.camera.height, limits,
                        max(bytes_per_pixel, 16 if grouped else 4))


@dataclass(frozen=True)
class FramePlan:
    """A frame from one sample a pixel: its tiles, the attribute targets it reads back, and
    how frame normalisation finds the peak of the whole picture before any tile is
    normalised: in the tile's own submit where the picture is one tile, otherwise in a first
    pass over the tiles."""

    windows: list[Window]
    colour: bool
    attributes: str | None
    reduce_first: bool
    reduce_in_place: bool


def plan_frame(scene: Scene, options: RenderOptions, outputs: tuple[str, ...] | None,
               geometry: SceneGeometry, limits: DeviceLimits) -> FramePlan:
    colour = outputs is None or "colour" in outputs
    kind = None if outputs is None else attribute_outputs.attribute_targets(outputs)
    windows = frame_windows(scene, options, geometry, limits,
                            4 if kind is None else attribute_outputs.KIND_BYTES[kind])
    reduce_in_place = options.normalise == "frame" and len(windows) == 1
    return FramePlan(windows, colour, kind,
                     colour and options.normalise == "frame" and not reduce_in_place,
                     reduce_in_place)


def faces_in_surface(geometry: SceneGeometry) -> bool:
    """Whether deferred Phong can carry each pixel's face in its surface target
    (surface_faces.wgsl): few enough objects and faces."""
    return len(geometry.draws) <= PICKED_MATERIALS and sum(
        draw.face_count for draw in geometry.draws) < SURFACE_FACE_LIMIT


def plan_tile(scene: Scene, options: RenderOptions, geometry: SceneGeometry, window: Window, *,
              reset_peak: bool, reduce: bool, to_pixels: bool, colour: bool = True,
              attributes: str | None = None) -> TilePlan:
    """One submit of a tile: the colour pass and the output passes asked for, then the
    `attributes` (see attributes.attribute_targets) for readback.

    `reduce` folds the tile's largest channel into the peak (zeroed first with `reset_peak`);
    `to_pixels` normalises into the pixel buffer. Depth and ids are left by the colour pass
    itself; normals, or attributes without `colour`, take an attribute pass of their own.
    """
    separate = attributes == "surface" or not colour
    copies: list[Pass] = [] if attributes is None else [AttributeCopies()]
    attribute_pass: list[Pass] = [AttributePass()] if attributes is not None and separate else []
    if not colour:
        return TilePlan(window, tuple(attribute_pass + copies), colour=False,
                        to_pixels=False, reset_peak=reset_peak, attributes=attributes)
    carried = None if separate else attributes
    # (the trace mode reads radiosity's vertex colours in its rays, not its surface)
    coloured = geometry.coloured and not (options.radiosity and options.mode == "trace")
    drawing = technique(options.mode, options.interpolation, len(scene.objects),
                        coloured or scene_textured(scene))
    deferred = drawing.deferred
    ids = "" if carried != "ids" else "surface" if deferred and faces_in_surface(
        geometry) else "target"
    # Saturated, gamma 1, the modes drawn in the render pass draw the picture itself.
    picture = (to_pixels and not reduce and not deferred
               and options.normalise in ("saturate", "clamp") and options.gamma == 1.0)
    traced = None
    if options.mode == "trace":
        traced = TracedLights(any(may_transmit(obj.material) for obj in scene.objects),
                              bool(scene.solids), tuple(groups_of(geometry, scene)))
    passes: list[Pass] = [ColourPass()] + ([] if picture else [OutputPass()])
    return TilePlan(
        window, tuple(passes + attribute_pass + copies), colour=True, to_pixels=to_pixels,
        reset_peak=reset_peak, attributes=attributes, drawing=drawing,
        model=scene_model(scene, options), ids=ids, picture=picture,
        keep_depth=deferred or bool(carried),
        outputs=(("reduce_peak",) if reduce else ()) + (("to_pixels",) if to_pixels else ()),
        traced=traced)
