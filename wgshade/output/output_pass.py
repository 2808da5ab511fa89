"""The output pass: the colour target, or deferred Phong's surface lit where it is covered, to
pixels; and on its way the frame's peak, for frame normalisation. In the trace mode deferred
lighting is where the rays are cast (trace.wgsl), its lights perhaps in groups, a pass each."""

from __future__ import annotations

from typing import Any

from wgshade.gpu.layout import normalise_mode_id
from wgshade.gpu.passes import Tile
from wgshade.gpu.pipelines import COVERED_RUNS, Rays, output_workgroups
from wgshade.gpu.shaders import Model
from wgshade.trace.light_groups import buffers, light_group_binding, light_group_table
from wgshade.trace.scene import trace_group, triangles_mapped_uv

INDIRECT_ENTRY_POINTS = ("light_runs", "colour_runs", "encode_runs")


class OutputPass:
    """The output passes (`reduce_peak`, `to_pixels`) over a tile's render target; deferred,
    they light the surface of the scene's objects in its covered runs of rows (COVERED_RUNS).

    To find the peak, the deferred surface is first lit into the lit colours ("colour"),
    which finds the peak as it lights, and then the same runs are encoded from there
    (`encode_runs`). So it is where the trace mode lights its lights in several groups, each
    pass adding its group's light to the lit colours.
    """

    def encode(self, encoder: Any, tile: Tile) -> None:
        plan, targets, context = tile.plan, tile.targets, tile.context
        model = plan.model if plan.deferred else None
        deferred = model is not None
        faces = plan.ids == "surface" and deferred
        traced, groups = None, 1
        if plan.traced is not None:
            context.write_uniform(buffers(context).table, light_group_table(plan.traced.ranges))
            groups = len(plan.traced.ranges)
            scene = trace_group(context, tile.geometry, tile.scene.solids)
            traced = (scene.group, Rays(transparent=plan.traced.transparent,
                                        solids=plan.traced.solids, shape_kinds=scene.shape_kinds,
                                        solid_arrays=scene.solid_arrays,
                                        eye_rays=scene.shape_kinds != 0
                                        or tile.scene.camera.aperture > 0.0
                                        or triangles_mapped_uv(tile.scene),
                                        grouped=groups > 1))
        entry_points = list(plan.outputs)
        if deferred and ("reduce_peak" in entry_points or groups > 1):
            for group in range(groups):
                encoder.clear_buffer(targets.covered_runs()[0], 0, 4)
                self._dispatch(encoder, tile, list(COVERED_RUNS["colour"]), model, faces,
                               traced, group, groups)
            entry_points = ["encode_runs"] if "to_pixels" in entry_points else []
        elif deferred:   # only the covered runs lit, their count cleared first
            encoder.clear_buffer(targets.covered_runs()[0], 0, 4)
            entry_points = [entry for entry_point in entry_points
                            for entry in COVERED_RUNS[entry_point]]
        self._dispatch(encoder, tile, entry_points, model, faces, traced, 0, groups)
        if plan.to_pixels and targets.readback is not targets.pixels:
            encoder.copy_buffer_to_buffer(targets.pixels, 0, targets.readback, 0,
                                          targets.width * targets.height * 4)

    @staticmethod
    def _dispatch(encoder: Any, tile: Tile, entry_points: list[str], model: Model | None,
                  faces: bool, traced: tuple[Any, Rays] | None, light_group: int,
                  light_groups: int) -> None:
        context, targets, options = tile.context, tile.targets, tile.options
        deferred = model is not None
        source = targets.source(deferred, faces)
        for entry_point in entry_points:
            compute_pass = encoder.begin_compute_pass()
            rays = traced[1] if deferred and traced is not None else None
            compute_pass.set_pipeline(context.pipelines.output(
                entry_point, normalise_mode_id(options.normalise), options.gamma != 1.0, model,
                max(len(tile.scene.objects), 1), faces, rays, quads=targets.width % 4 == 0))
            compute_pass.set_bind_group(0, source.output_group)
            if deferred:
                compute_pass.set_bind_group(1, context.lighting_group())
            if rays is not None and traced is not None:
                compute_pass.set_bind_group(2, traced[0])
                compute_pass.set_bind_group(3, light_group_binding(
                    context, targets, light_group, light_groups > 1))
            if entry_point in INDIRECT_ENTRY_POINTS:
                compute_pass.dispatch_workgroups_indirect(targets.covered_runs()[1], 0)
            else:
                compute_pass.dispatch_workgroups(*output_workgroups(
                    entry_point, deferred, targets.width, targets.height))
            compute_pass.end()
            if entry_point == "size_runs_dispatch":
                runs, dispatch = targets.covered_runs()
                encoder.copy_buffer_to_buffer(runs, 4, dispatch, 0, 12)
