"""A tile size's render targets and readback buffers, each made on first use, and the tile's
pixels and attributes read back from them."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from wgshade.gpu.bindings import group_entries
from wgshade.gpu.context import GpuContext
from wgshade.gpu.layout import (
    COLOUR_FORMAT,
    DEPTH_FORMAT,
    IDS_FORMAT,
    NORMAL_FORMAT,
    PICTURE_FORMAT,
    SURFACE_FORMAT,
)
from wgshade.gpu.pipelines import OUTPUT_WORKGROUP_SIZE
from wgshade.gpu.readback import ReadbackPool
from wgshade.output import attributes as attribute_outputs

# Output bind groups kept for each tile size and kind of source, one for each pixel buffer.
SOURCES_KEPT = 4


@dataclass
class FrameSource:
    """The render pass's target and the output pass's bind group that reads it, made for the
    frame's pixel buffer and record of ids (`bound`)."""

    view: Any
    output_group: Any
    bound: tuple[Any, Any]


@dataclass
class FrameTargets:
    """Render targets and readback buffers for one tile size."""

    context: GpuContext
    width: int
    height: int
    depth_view: Any
    # the buffer the output pass writes pixels into, and the one they are read back from
    # (the same where storage maps): `readback` taken from `pixel_pool` for each tile
    pixels: Any
    pixel_pool: ReadbackPool
    readback: Any = None
    # by whether the frame is lit deferred and whether its surface carries faces (source()):
    # the colour target or the surface target (made on first use), bound with the pixel
    # buffers of the last SOURCES_KEPT tiles, the newest first (a caller that keeps its last
    # picture while the next is drawn has the next drawn into another buffer)
    sources: dict[tuple[bool, bool], list[FrameSource]] = field(default_factory=dict)
    depth_texture: Any = None
    # the attribute pass's targets and their readback buffers, by name (made on first use)
    attribute_views: dict[str, Any] = field(default_factory=dict)
    attribute_readback: dict[str, Any] = field(default_factory=dict)
    # deferred lighting's record of objects, faces and depths (surface_faces.wgsl) and the
    # buffer it is read back from (the same where storage maps), taken for each tile that
    # records, from `recorded_pool` (made on first use)
    recorded: tuple[Any, Any] | None = None
    recorded_pool: ReadbackPool | None = None
    recorded_storage: Any = None   # the record where storage cannot be mapped
    # deferred lighting's list of the covered runs of rows, and its indirect dispatch
    # (covered_runs.wgsl), made on first use
    _covered_runs: tuple[Any, Any] | None = None
    # the colours deferred lighting leaves to find a frame's peak in (made on first use)
    _lit_colours: Any = None
    # whether the last tile encoded left its objects, faces and depth in `recorded`, rather
    # than in targets copied out
    recorded_ids: bool = False
    # the picture's own target (PICTURE_FORMAT), its view, the pool of buffers it is copied
    # into and their bytes a row (made on first use); whether `readback` is one of them
    _picture: tuple[Any, Any, ReadbackPool, int] | None = None
    readback_is_picture: bool = False
    # the trace mode's sums of its groups of lights (trace.wgsl's light_sums), and the traced
    # pass's group 3 by the index of its group of lights and whether there are several
    light_sums: Any = None
    light_group_bindings: dict[tuple[int, bool], Any] = field(default_factory=dict)

    @classmethod
    def create(cls, context: GpuContext, width: int, height: int) -> FrameTargets:
        wgpu, gpu = context.wgpu, context.device.device
        depth = gpu.create_texture(size=(width, height, 1), format=DEPTH_FORMAT,
                                   usage=wgpu.TextureUsage.RENDER_ATTACHMENT
                                   | wgpu.TextureUsage.TEXTURE_BINDING
                                   | wgpu.TextureUsage.COPY_SRC)
        pixels, pool = context.readback_buffers(width * height * 4)
        return cls(context, width, height, depth.create_view(), pixels, pool,
                   depth_texture=depth)

    def attribute_target(self, name: str) -> tuple[Any, Any, Any]:
        """The attribute pass's texture `name` ("depth": the frame's depth texture, "ids",
        "normal"), its view, and the buffer it is copied into for readback."""
        wgpu, gpu = self.context.wgpu, self.context.device.device
        if name not in self.attribute_readback:
            if name == "depth":
                self.attribute_views[name] = (self.depth_texture, self.depth_view)
            else:
                texture = gpu.create_texture(
                    size=(self.width, self.height, 1),
                    format=IDS_FORMAT if name == "ids" else NORMAL_FORMAT,
                    usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC)
                self.attribute_views[name] = (texture, texture.create_view())
            row = attribute_outputs.bytes_per_row(self.width, name)
            self.attribute_readback[name] = gpu.create_buffer(
                size=row * self.height,
                usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
        return (*self.attribute_views[name], self.attribute_readback[name])

    def take_readback(self, picture: bool) -> None:
        """A pixel buffer for the tile about to be encoded: one the picture's own target is
        copied into (`picture`), or one the output pass writes."""
        self.readback_is_picture = picture
        if picture:
            self.readback = self.picture_target()[2].take()
            return
        self.readback = self.pixel_pool.take()
        if self.context.device.mappable_storage:
            self.pixels = self.readback

    def picture_target(self) -> tuple[Any, Any, ReadbackPool, int]:
        """The tile's picture target, its view, the pool of buffers it is copied into, and
        their bytes a row (a multiple of 256, as copies from textures keep)."""
        if self._picture is None:
            wgpu, gpu = self.context.wgpu, self.context.device.device
            texture = gpu.create_texture(size=(self.width, self.height, 1),
                                         format=PICTURE_FORMAT,
                                         usage=wgpu.TextureUsage.RENDER_ATTACHMENT
                                         | wgpu.TextureUsage.COPY_SRC)
            row = -(-self.width * 4 // 256) * 256
            size = row * self.height
            pool = ReadbackPool(lambda: gpu.create_buffer(
                size=size, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST))
            self._picture = (texture, texture.create_view(), pool, row)
        return self._picture

    def take_recorded(self) -> None:
        """The buffers deferred lighting records objects, faces and depths in (12 bytes a
        pixel) for the tile about to be encoded, and reads them back from."""
        if self.recorded_pool is None:
            self.recorded_storage, self.recorded_pool = self.context.readback_buffers(
                self.width * self.height * 12)
        readback = self.recorded_pool.take()
        storage = self.recorded_storage
        self.recorded = (readback if storage is None else storage, readback)

    def source(self, deferred: bool, faces: bool = False) -> FrameSource:
        """The output pass's source: the surface target (`deferred`) or the colour target."""
        assert not faces or self.recorded is not None
        bound = (self.pixels, self.recorded[0] if faces else None)
        kept = self.sources.setdefault((deferred, faces), [])
        for source in kept:
            if all(a is b for a, b in zip(source.bound, bound)):
                return source
        context = self.context
        wgpu, gpu = context.wgpu, context.device.device
        if kept:   # the same target, bound with this tile's buffers
            view = kept[0].view
        elif faces:  # the same surface target, recorded from
            view = self.source(True).view
        else:
            view = gpu.create_texture(size=(self.width, self.height, 1),
                                      format=SURFACE_FORMAT if deferred else COLOUR_FORMAT,
                                      usage=wgpu.TextureUsage.RENDER_ATTACHMENT
                                      | wgpu.TextureUsage.STORAGE_BINDING).create_view()
        resources: dict[str, Any] = {
            "output": {"buffer": context.output_buffer}, "source": view,
            "pixels": {"buffer": self.pixels},
            "peak": {"buffer": context.peak, "offset": 0, "size": 4}}
        if deferred:
            # Lighting rebuilds each pixel's point from its depth. To find the peak it lights
            # into the lit colours, which encode_runs then encodes.
            resources.update(depth=self.depth_view, lit_colours={"buffer": self.lit_colours()},
                             covered_runs={"buffer": self.covered_runs()[0]},
                             edge_sampler=context.edge_sampler)
        if faces:
            resources["recorded"] = {"buffer": bound[1]}
        source = FrameSource(view, gpu.create_bind_group(
            layout=context.pipelines.output_layouts[deferred, faces],
            entries=group_entries("output", resources)), bound)
        kept[:] = [source] + kept[:SOURCES_KEPT - 1]
        return source

    def lit_colours(self) -> Any:
        """The colours deferred lighting leaves where a frame is lit to find its peak (four
        16-bit floats a pixel, deferred_lighting.wgsl), made on first use."""
        if self._lit_colours is None:
            self._lit_colours = self.context.device.device.create_buffer(
                size=8 * self.width * self.height, usage=self.context.wgpu.BufferUsage.STORAGE)
        return self._lit_colours

    def covered_runs(self) -> tuple[Any, Any]:
        """The list of covered runs (a count, the dispatch over them, then the runs) and the
        buffer that dispatch is copied into, for deferred lighting of the targets' tiles."""
        if self._covered_runs is None:
            usage, gpu = self.context.wgpu.BufferUsage, self.context.device.device
            runs = -(-self.width // OUTPUT_WORKGROUP_SIZE) * self.height
            self._covered_runs = (
                gpu.create_buffer(size=16 + 4 * runs,
                                  usage=usage.STORAGE | usage.COPY_SRC | usage.COPY_DST),
                gpu.create_buffer(size=12, usage=usage.INDIRECT | usage.COPY_DST))
        return self._covered_runs

    # ----- readback

    def read_tile(self, into: np.ndarray | None) -> np.ndarray:
        """The tile's pixels, copied into `into`, or (None: the tile is the whole picture)
        lent as they are (readback.py)."""
        buffer, pool = self.readback, self.pixel_pool
        row = self.width * 4
        if self.readback_is_picture:   # (rows padded to a multiple of 256 bytes)
            _, _, pool, row = self.picture_target()
            if into is None and row != self.width * 4:   # a picture of whole rows
                into = np.empty((self.height, self.width, 4), np.uint8)
        shape = (self.height, row // 4, 4)
        read = self.context.wgpu.MapMode.READ
        if into is None:
            return pool.lend(buffer, read).reshape(shape)[:, :self.width]
        buffer.map_sync(read)
        try:
            into[...] = np.frombuffer(buffer.read_mapped(copy=False), np.uint8).reshape(
                shape)[:, :self.width]
        finally:
            buffer.unmap()
        pool.put_back(buffer)
        return into

    def read_attributes(self, kind: str, into: dict[str, np.ndarray],
                        window: tuple[int, int, int, int],
                        depth_to: Callable[[np.ndarray, np.ndarray], None],
                        whole: bool = False) -> None:
        """The tile's attribute targets, read back into the picture's arrays `into`; the raw
        depth turned into distances by `depth_to(raw, out)` as it is read. Where the tile is
        the `whole` picture, deferred lighting's record of ids is lent (readback.py), not
        copied."""
        x, y, width, height = window
        read = self.context.wgpu.MapMode.READ
        if self.recorded_ids:
            assert self.recorded is not None and self.recorded_pool is not None
            buffer, pool, pixels = self.recorded[1], self.recorded_pool, width * height
            if whole:   # ids and depth (turned into distances in place) are views of it
                words = pool.lend(buffer, read).view(np.uint32)
                into["ids"] = words[:2 * pixels].view(np.int32).reshape(height, width, 2)
                into["depth"] = words[2 * pixels:].view(np.float32).reshape(height, width)
                depth_to(into["depth"], into["depth"])
                return
            buffer.map_sync(read)
            try:
                words = np.frombuffer(buffer.read_mapped(copy=False), np.uint32)
                into["ids"][y:y + height, x:x + width] = \
                    words[:2 * pixels].view(np.int32).reshape(height, width, 2)
                depth_to(words[2 * pixels:].view(np.float32).reshape(height, width),
                         into["depth"][y:y + height, x:x + width])
            finally:
                buffer.unmap()
            pool.put_back(buffer)
            return
        for name in attribute_outputs.target_names(kind):
            buffer = self.attribute_target(name)[2]
            row = attribute_outputs.bytes_per_row(width, name)
            dtype = np.int32 if name == "ids" else np.float32
            buffer.map_sync(read)
            try:
                data = np.frombuffer(buffer.read_mapped(copy=False), np.uint8)
                rows = data.reshape(height, row)[:, :width * attribute_outputs.TARGET_BYTES[name]]
                tile = into[name][y:y + height, x:x + width]
                if name == "depth":
                    depth_to(rows.view(dtype), tile)
                else:
                    tile[...] = rows.view(dtype).reshape(tile.shape)
            finally:
                buffer.unmap()
