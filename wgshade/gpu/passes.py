"""The one small interface every pass encodes itself through, and the tile it encodes: a frame is
planned without the device (wgshade.plan), then each of its tiles' passes encodes itself into
one command encoder, and the tile is submitted once."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

from wgshade.gpu.context import GpuContext
from wgshade.gpu.geometry import SceneGeometry
from wgshade.gpu.shaders import Model
from wgshade.gpu.techniques import Technique
from wgshade.scene.objects import Scene
from wgshade.scene.options import RenderOptions

if TYPE_CHECKING:
    from wgshade.output.targets import FrameTargets


@dataclass(frozen=True)
class TracedLights:
    """The trace mode's rays in a tile: what the traced output pass is compiled for, and its
    lights' groups, a pass each where one pass ran past llvmpipe's loop limit (trace.wgsl)."""

    transparent: bool
    solids: bool
    ranges: tuple[tuple[int, int], ...]   # (first, end) of each group of lights


@dataclass(frozen=True)
class TilePlan:
    """What one submit of a frame's tile does, decided without the device."""

    window: tuple[int, int, int, int]
    passes: tuple[Pass, ...]
    colour: bool
    to_pixels: bool
    reset_peak: bool
    attributes: str | None = None   # the attribute targets read back (attributes.py)
    # The colour pass: how it draws, what its lighting is compiled for, where each pixel's
    # object and face go ("": nowhere, "surface": deferred lighting's record, "target": a
    # target of their own), whether it draws the picture itself (no output pass), whether its
    # depth is kept for the passes after it.
    drawing: Technique | None = None
    model: Model | None = None
    ids: str = ""
    picture: bool = False
    keep_depth: bool = False
    outputs: tuple[str, ...] = ()   # the output pass's entry points
    traced: TracedLights | None = None

    @property
    def deferred(self) -> bool:
        return self.drawing is not None and self.drawing.deferred


@dataclass
class Tile:
    """A tile being encoded: the scene as drawn, its uploaded geometry, the tile size's
    targets and the plan."""

    context: GpuContext
    scene: Scene
    options: RenderOptions
    geometry: SceneGeometry
    targets: FrameTargets
    plan: TilePlan


class Pass(Protocol):
    """One pass of a tile (raster colour, attributes, output, ...): it encodes its work."""

    def encode(self, encoder: Any, tile: Tile) -> None: ...
