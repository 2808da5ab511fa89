"""The trace mode's lights in groups: where one traced pass with every light runs past
llvmpipe's limit of loop steps a pixel (trace.wgsl counts the pixels it cut short), the lights
are lit in more groups, a pass each, their sums added up; a warning where even the most
groups do not keep within it."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from wgshade.gpu.bindings import group_entries
from wgshade.gpu.context import GpuContext
from wgshade.gpu.geometry import SceneGeometry
from wgshade.scene.errors import SceneWarning
from wgshade.scene.objects import Scene
from wgshade.scene.options import RenderOptions

if TYPE_CHECKING:
    from wgshade.output.targets import FrameTargets

# The lights are lit in at most this many groups; each try multiplies the count of groups by
# LIGHT_GROUP_GROWTH. Each group's entry in the table of groups starts at a multiple of the
# alignment that uniform bindings' offsets keep to.
MAX_LIGHT_GROUPS = 64
LIGHT_GROUP_GROWTH = 4
UNIFORM_OFFSET_ALIGNMENT = 256
# trace.wgsl's LightGroup.step
ALL_LIGHTS, FIRST_GROUP, MIDDLE_GROUP, LAST_GROUP = range(4)


def light_group_ranges(light_count: int, groups: int) -> list[tuple[int, int]]:
    """(first, end) of each group when `light_count` lights are lit in about `groups`
    groups of equal size: one group, perhaps empty, for one."""
    size = max(math.ceil(light_count / max(groups, 1)), 1)
    return [(first, min(first + size, light_count))
            for first in range(0, max(light_count, 1), size)]


def light_group_table(ranges: Sequence[tuple[int, int]]) -> np.ndarray:
    """trace.wgsl's LightGroup for each group, one at each aligned offset."""
    words = UNIFORM_OFFSET_ALIGNMENT // 4
    table = np.zeros((len(ranges), words), np.uint32)
    for index, (first, end) in enumerate(ranges):
        step = (ALL_LIGHTS if len(ranges) == 1 else FIRST_GROUP if index == 0
                else LAST_GROUP if index == len(ranges) - 1 else MIDDLE_GROUP)
        table[index, :4] = (first, end, step, 2)
    return table


def groups_of(geometry: SceneGeometry, scene: Scene) -> list[tuple[int, int]]:
    """The groups the scene's lights are lit in now, on this geometry."""
    return light_group_ranges(len(scene.lights), geometry.light_groups.get(len(scene.lights), 1))


class LightGroupBuffers:
    """The traced pass's count of pixels whose loops llvmpipe cut short, and each group of
    lights' first and end light, step and the constant 2 (trace.wgsl's LightGroup), one at each
    offset at which a uniform binding may start."""

    def __init__(self, context: GpuContext) -> None:
        usage = context.wgpu.BufferUsage
        gpu = context.device.device
        self.loop_limit_hits = gpu.create_buffer(
            size=16, usage=usage.STORAGE | usage.COPY_DST | usage.COPY_SRC)
        self.table = context.uniform(MAX_LIGHT_GROUPS * UNIFORM_OFFSET_ALIGNMENT)
        self.no_light_sums = gpu.create_buffer(size=16, usage=usage.STORAGE)


def buffers(context: GpuContext) -> LightGroupBuffers:
    return context.shared("trace.light_groups", LightGroupBuffers)


def light_group_binding(context: GpuContext, targets: FrameTargets, index: int,
                        grouped: bool) -> Any:
    """The traced pass's group 3 (trace.wgsl) for the `index`th group of lights; `grouped`:
    one of several, whose sums it adds to."""
    key = (index, grouped)
    if key not in targets.light_group_bindings:
        if grouped and targets.light_sums is None:
            targets.light_sums = context.device.device.create_buffer(
                size=targets.width * targets.height * 16,
                usage=context.wgpu.BufferUsage.STORAGE)
        kept = buffers(context)
        sums = targets.light_sums if grouped else kept.no_light_sums
        targets.light_group_bindings[key] = context.device.device.create_bind_group(
            layout=context.pipelines.light_group_layout,
            entries=group_entries("light_group", {
                "group": {"buffer": kept.table, "offset": index * UNIFORM_OFFSET_ALIGNMENT,
                          "size": 16},
                "loop_limit_hits": {"buffer": kept.loop_limit_hits}, "sums": {"buffer": sums}}))
    return targets.light_group_bindings[key]


def within_loop_limit(context: GpuContext, geometry_of: Callable[[Scene], SceneGeometry],
                      scenes: Sequence[Scene], options: RenderOptions,
                      run: Callable[[], Any]) -> Any:
    """run()'s result; in the trace mode, run again with the scenes' lights in more groups (a
    pass each) while some pixel's loops ran past llvmpipe's limit, and a warning where even
    the most groups do."""
    if options.mode != "trace":
        return run()
    hits_buffer = buffers(context).loop_limit_hits
    while True:
        context.device.queue.write_buffer(hits_buffer, 0, np.zeros(4, np.uint32))
        result = run()
        hits = int(context.read_words(hits_buffer)[0])
        if hits == 0 or not more_light_groups(geometry_of, scenes):
            break
    geometry = geometry_of(scenes[0])
    if hits and not geometry.loop_limit_warned:
        geometry.loop_limit_warned = True
        warnings.warn(f"trace mode: {hits} pixels ran past llvmpipe's limit of 65,535 "
                      "loop steps a pixel, even with their lights lit in groups, or sent a "
                      "shadow ray through more than 1,024 transparent surfaces: their "
                      "shadows or reflections are cut short, those shadows blocked (a lower "
                      "maxdepth, a higher cutoff or fewer lights keep within it)", SceneWarning,
                      stacklevel=5)
    return result


def more_light_groups(geometry_of: Callable[[Scene], SceneGeometry],
                      scenes: Sequence[Scene]) -> bool:
    """Whether the scenes' lights could be split into more groups (and now are)."""
    grew = False
    for scene in scenes:
        geometry = geometry_of(scene)
        count = len(scene.lights)
        groups = geometry.light_groups.get(count, 1)
        most = min(count, MAX_LIGHT_GROUPS)
        if groups < most:
            geometry.light_groups[count] = min(groups * LIGHT_GROUP_GROWTH, most)
            grew = True
    return grew
