"""Outputs beyond colour: the attribute pass (each pixel's depth, object and face, normal) where
the colour pass does not leave them, and the copies of its targets for readback."""

from __future__ import annotations

from typing import Any

from wgshade.gpu.passes import Tile
from wgshade.output import attributes as attribute_outputs

CLEARS = {"ids": (-1.0, -1.0, 0.0, 0.0), "normal": (0.0, 0.0, 0.0, 0.0)}


class AttributePass:
    """The attribute pass into the frame's depth and the asked-for kind's targets: smooth
    (vertex normals) in every mode but flat."""

    def encode(self, encoder: Any, tile: Tile) -> None:
        context, geometry, targets = tile.context, tile.geometry, tile.targets
        kind = tile.plan.attributes
        assert kind is not None
        smooth = tile.options.mode != "flat"
        wgpu = context.wgpu
        names = attribute_outputs.target_names(kind)
        render_pass = encoder.begin_render_pass(
            color_attachments=[{"view": targets.attribute_target(name)[1],
                                "clear_value": CLEARS[name], "load_op": wgpu.LoadOp.clear,
                                "store_op": wgpu.StoreOp.store}
                               for name in names if name != "depth"],
            depth_stencil_attachment={"view": targets.depth_view, "depth_clear_value": 0.0,
                                      "depth_load_op": wgpu.LoadOp.clear,
                                      "depth_store_op": wgpu.StoreOp.store})
        if geometry.draws:
            render_pass.set_bind_group(0, context.scene_group(
                geometry.positions, geometry.indices, geometry.colours, geometry.uvs), [0])
            if smooth:
                buffers = geometry.positions, geometry.normals(context), geometry.indices
            else:
                buffers = geometry.flat_buffers(context)[:3]
            render_pass.set_vertex_buffer(0, buffers[0])
            render_pass.set_vertex_buffer(1, buffers[1])
            render_pass.set_index_buffer(buffers[2], wgpu.IndexFormat.uint32)
            for draw in geometry.draws:
                render_pass.set_pipeline(context.pipelines.attributes(
                    draw.culled_from(tile.scene.camera), smooth, kind))
                render_pass.draw_indexed(3 * draw.face_count, 1, 3 * draw.first_face, 0,
                                         draw.object_index)
        render_pass.end()


class AttributeCopies:
    """The asked-for kind's targets (or what deferred lighting recorded) copied into their
    readback buffers."""

    def encode(self, encoder: Any, tile: Tile) -> None:
        targets, wgpu, kind = tile.targets, tile.context.wgpu, tile.plan.attributes
        assert kind is not None
        if targets.recorded_ids:
            assert targets.recorded is not None
            recorded, readback = targets.recorded
            if readback is not recorded:
                encoder.copy_buffer_to_buffer(recorded, 0, readback, 0, recorded.size)
            return
        for name in attribute_outputs.target_names(kind):
            texture, _, buffer = targets.attribute_target(name)
            encoder.copy_texture_to_buffer(
                {"texture": texture,
                 "aspect": wgpu.TextureAspect.depth_only if name == "depth"
                 else wgpu.TextureAspect.all},
                {"buffer": buffer, "offset": 0,
                 "bytes_per_row": attribute_outputs.bytes_per_row(targets.width, name),
                 "rows_per_image": targets.height},
                (targets.width, targets.height, 1))
