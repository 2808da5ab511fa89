"""The raster modes' render pass: every object drawn with its technique's buffers and pipeline,
into the picture's own target, the colour target (linear colour for the output pass) or deferred
Phong's surface target."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from wgshade.gpu.layout import MATERIAL_STRIDE
from wgshade.gpu.passes import Tile
from wgshade.gpu.pipelines import PipelineKey
from wgshade.gpu.techniques import WIREFRAME, Technique
from wgshade.scene.errors import SceneWarning
from wgshade.scene.objects import Scene


def scene_textured(scene: Scene) -> bool:
    """Whether an object of the scene has a texture and the coordinates to draw it."""
    return any(obj.material.texture is not None and obj.mesh.uvs is not None
               for obj in scene.objects)


def drawn_textures(scene: Scene, drawing: Technique) -> list[np.ndarray | None]:
    """Each object's texture as this technique draws it: textures are drawn with perspective-
    correct interpolation (screen-space and scan-line Gouraud and Phong, and the wire frame,
    draw the material's colours), on meshes with texture coordinates."""
    textures = [obj.material.texture if obj.mesh.uvs is not None else None
                for obj in scene.objects]
    if any(obj.material.texture is not None and obj.mesh.uvs is None for obj in scene.objects):
        warnings.warn("a textured material is on a mesh without texture coordinates (uvs): it "
                      "is drawn in its colours alone", SceneWarning, stacklevel=5)
    if drawing.vertices in ("pulled", "edges"):
        if drawing.vertices == "pulled" and any(t is not None for t in textures):
            warnings.warn("textures are drawn with perspective interpolation only: with screen "
                          "or scanline interpolation the textured objects show their "
                          "materials' colours", SceneWarning, stacklevel=5)
        return [None] * len(textures)
    return textures


class ColourPass:
    """The render pass of the tile's colour: its target cleared (the picture's to the
    background, the colour target to alpha 0) or, for deferred Phong, loaded (lighting tells
    background by depth: on lavapipe a clear is a pass over the whole target's memory)."""

    def encode(self, encoder: Any, tile: Tile) -> None:
        context, plan, targets, scene = tile.context, tile.plan, tile.targets, tile.scene
        wgpu = context.wgpu
        assert plan.drawing is not None
        deferred = plan.deferred
        targets.recorded_ids = plan.ids == "surface"
        if targets.recorded_ids:
            targets.take_recorded()
        targets.take_readback(plan.picture)
        view = (targets.picture_target()[1] if plan.picture
                else targets.source(deferred).view)
        clear = (*np.clip(scene.background, 0.0, 1.0), 1.0) if plan.picture \
            else (0.0, 0.0, 0.0, 0.0)
        attachments = [{"view": view, "clear_value": clear,
                        "load_op": wgpu.LoadOp.load if deferred else wgpu.LoadOp.clear,
                        "store_op": wgpu.StoreOp.store}]
        if plan.ids == "target":
            attachments.append({"view": targets.attribute_target("ids")[1],
                                "clear_value": (-1.0, -1.0, 0.0, 0.0),
                                "load_op": wgpu.LoadOp.clear, "store_op": wgpu.StoreOp.store})
        render_pass = encoder.begin_render_pass(
            color_attachments=attachments,
            depth_stencil_attachment={"view": targets.depth_view, "depth_clear_value": 0.0,
                                      "depth_load_op": wgpu.LoadOp.clear,
                                      "depth_store_op": (wgpu.StoreOp.store if plan.keep_depth
                                                         else wgpu.StoreOp.discard)})
        if tile.geometry.draws:
            lit_here = plan.drawing.lit in ("vertex", "fragment")
            encode_draws(render_pass, tile, plan.drawing, plan.model if lit_here else None)
        render_pass.end()
        if plan.picture:
            texture, _, _, row = targets.picture_target()
            encoder.copy_texture_to_buffer(
                {"texture": texture},
                {"buffer": targets.readback, "bytes_per_row": row,
                 "rows_per_image": targets.height},
                (targets.width, targets.height, 1))


def encode_draws(render_pass: Any, tile: Tile, drawing: Technique, model: Any) -> None:
    """Every object's draw with the technique's buffers; the wire frame draws all faces
    (into depth, unless every edge is shown) before any edge."""
    context, geometry, scene, options = tile.context, tile.geometry, tile.scene, tile.options
    ids, picture = tile.plan.ids, tile.plan.picture
    wgpu = context.wgpu
    colours, uvs = geometry.colours, geometry.uvs
    pulled = drawing.vertices == "pulled"
    if ids == "surface":
        positions, _, flat_indices, _, _ = geometry.flat_buffers(context)
        render_pass.set_vertex_buffer(0, positions)
        for slot, buffer in enumerate(geometry.provoking_buffers(context), start=1):
            render_pass.set_vertex_buffer(slot, buffer)
        render_pass.set_index_buffer(flat_indices, wgpu.IndexFormat.uint32)
    elif pulled:
        render_pass.set_bind_group(1, geometry.polygon_group(context, drawing.whole_polygons))
    elif drawing.vertices == "provoking":
        positions, face_data, flat_indices, colours, uvs = geometry.flat_buffers(context)
        render_pass.set_vertex_buffer(0, positions)
        render_pass.set_vertex_buffer(1, face_data)
        render_pass.set_index_buffer(flat_indices, wgpu.IndexFormat.uint32)
    elif drawing.vertices == "indexed":
        render_pass.set_vertex_buffer(0, geometry.positions)
        render_pass.set_vertex_buffer(1, geometry.normals(context))
        render_pass.set_index_buffer(geometry.indices, wgpu.IndexFormat.uint32)
    if not pulled and drawing is not WIREFRAME:
        render_pass.set_bind_group(1, context.empty_group)
    scene_group = context.scene_group(geometry.positions, geometry.indices, colours, uvs)
    pipelines = context.pipelines
    if drawing is WIREFRAME:
        wire_group, band_starts = geometry.wire_group(context, scene.camera.towards_viewer())
        render_pass.set_bind_group(1, wire_group)
        assert geometry.wire_corners is not None
        for slot, buffer in enumerate(geometry.wire_corners):
            render_pass.set_vertex_buffer(slot, buffer)
        for draw in geometry.draws:
            cull = draw.culled_from(scene.camera) and not options.all_edges
            render_pass.set_pipeline(pipelines.render(PipelineKey(
                drawing, cull, None, all_edges=options.all_edges, picture=picture)))
            render_pass.set_bind_group(0, scene_group, [draw.object_index * MATERIAL_STRIDE])
            render_pass.draw(3 * draw.face_count, 1, 3 * draw.first_face)
        render_pass.set_pipeline(pipelines.render(PipelineKey(
            drawing, False, None, "bands", all_edges=options.all_edges, picture=picture)))
        render_pass.draw(6 * band_starts[-1], 1, 0)
        return
    textures = drawn_textures(scene, drawing)
    context.keep_textures(textures)   # a texture no object draws any more is let go
    for draw in geometry.draws:
        render_pass.set_pipeline(pipelines.render(PipelineKey(
            drawing, draw.culled_from(scene.camera), model, coloured=geometry.coloured,
            textured=any(texture is not None for texture in textures), ids=ids,
            picture=picture)))
        render_pass.set_bind_group(0, scene_group, [draw.object_index * MATERIAL_STRIDE])
        render_pass.set_bind_group(2, context.texture_group(textures[draw.object_index]))
        if not pulled:
            render_pass.draw_indexed(3 * draw.face_count, 1, 3 * draw.first_face)
        else:
            render_pass.draw(3 * draw.face_count, 1, 3 * draw.first_face)
