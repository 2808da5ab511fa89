"""What every pass stands on: the device, its pipeline cache, the buffers that every frame shares
(the frame, output, light and material uniforms, the peak) and the ways buffers are made,
written and bound."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from wgshade.gpu import layout
from wgshade.gpu.bindings import group_entries
from wgshade.gpu.device import Device
from wgshade.gpu.kept import KeptByIdentity
from wgshade.gpu.layout import MATERIAL_STRIDE, MAX_DEFERRED_OBJECTS
from wgshade.gpu.pipelines import PipelineCache
from wgshade.gpu.readback import ReadbackPool
from wgshade.scene.errors import InputError

T = TypeVar("T")

# Texture bind groups kept at most (those of the scene drawn last are kept while it draws them).
TEXTURES_KEPT = 1 << 16


class GpuContext:
    """The device and what the passes share on it. Made once per Renderer, under the device's
    lock."""

    def __init__(self, device: Device) -> None:
        import wgpu

        self.wgpu = wgpu
        self.device = device
        self.pipelines = PipelineCache(device.device)
        usage = wgpu.BufferUsage
        gpu = device.device
        self.frame_buffer = gpu.create_buffer(size=layout.dtype(layout.FRAME).itemsize,
                                              usage=usage.UNIFORM | usage.COPY_DST)
        self.output_buffer = gpu.create_buffer(size=layout.dtype(layout.OUTPUT).itemsize,
                                               usage=usage.UNIFORM | usage.COPY_DST)
        self.peak = gpu.create_buffer(size=16,
                                      usage=usage.STORAGE | usage.COPY_DST | usage.COPY_SRC)
        self._words_readback = gpu.create_buffer(size=16, usage=usage.MAP_READ | usage.COPY_DST)
        self.lights = self.uniform(layout.dtype(layout.LIGHT).itemsize)
        self.materials = self.uniform(MATERIAL_STRIDE)   # one slot an object, dynamic offsets
        # Deferred lighting's materials: a uniform array as large as a binding holds.
        self.material_table = self.uniform(MAX_DEFERRED_OBJECTS
                                           * layout.dtype(layout.MATERIAL).itemsize)
        # cos^n tabulated per object for `power table`, and the powers it was made for
        self.power_table = self.upload(np.zeros(4, np.float32), usage.STORAGE)
        self.table_powers: tuple[float, ...] = ()
        # Rayshade's noise tables and the scene's solid textures (gpu/solid_textures.py), and
        # the bytes they were made of
        self.solid_textures = self.upload(np.zeros(4, np.float32), usage.STORAGE)
        self.texture_bytes = b""
        # Its first 64 KiB again, as a uniform (textures.wgsl's texture_head): llvmpipe
        # gathers a uniform array's words at once, a storage buffer's a lane at a time
        self.texture_head = self.uniform(layout.TEXTURE_HEAD_FLOATS * 4)
        self.empty_group = gpu.create_bind_group(layout=self.pipelines.empty_layout, entries=[])
        # glTF's defaults: linear filtering, repeating beyond 0..1.
        self._sampler = gpu.create_sampler(address_mode_u="repeat", address_mode_v="repeat",
                                           mag_filter="linear", min_filter="linear")
        self.edge_sampler = gpu.create_sampler()   # (clamped to the edges, nearest)
        # the bytes last written into each uniform buffer (write_uniform), with the buffer
        self._uniform_bytes: dict[int, tuple[Any, bytes]] = {}
        self._scene_groups: KeptByIdentity[Any] = KeptByIdentity()
        self._lighting_groups: KeptByIdentity[Any] = KeptByIdentity()
        # Textures by their texels: those of the last scene drawn, and the 1x1 white one.
        self._textures: KeptByIdentity[Any] = KeptByIdentity(TEXTURES_KEPT)
        self._shared: dict[str, Any] = {}

    def shared(self, name: str, make: Callable[[GpuContext], T]) -> T:
        """What a kind of pass keeps on the device across frames (the trace mode's groups of
        lights, ...), made by make(context) on first use: the context need not know it."""
        if name not in self._shared:
            self._shared[name] = make(self)
        return self._shared[name]  # type: ignore[no-any-return]

    # ----- buffers

    def write_uniform(self, buffer: Any, data: np.ndarray) -> None:
        """`data` into the uniform `buffer`, unless it holds those very bytes already (a
        frame that moves only a light rewrites only the lights)."""
        raw = data.tobytes()
        last = self._uniform_bytes.get(id(buffer))
        if last is not None and last[0] is buffer and last[1] == raw:
            return
        self._uniform_bytes[id(buffer)] = (buffer, raw)
        self.device.queue.write_buffer(buffer, 0, raw)

    def uniform(self, size: int) -> Any:
        usage = self.wgpu.BufferUsage
        return self.device.device.create_buffer(size=size, usage=usage.UNIFORM | usage.COPY_DST)

    def upload(self, data: np.ndarray, usage: int) -> Any:
        data = np.ascontiguousarray(data)
        buffer = self.device.device.create_buffer(size=max(data.nbytes, 16),
                                                  usage=usage | self.wgpu.BufferUsage.COPY_DST)
        if data.nbytes:
            self.device.queue.write_buffer(buffer, 0, data)
        return buffer

    def readback_buffers(self, size: int) -> tuple[Any, ReadbackPool]:
        """For an output pass that writes `size` bytes to read back: the storage buffer it
        writes (None where storage maps: it writes the readback buffer itself) and the pool of
        readback buffers."""
        usage, gpu = self.wgpu.BufferUsage, self.device.device
        if self.device.mappable_storage:
            return None, ReadbackPool(
                lambda: gpu.create_buffer(size=size, usage=usage.STORAGE | usage.MAP_READ))
        return (gpu.create_buffer(size=size, usage=usage.STORAGE | usage.COPY_SRC),
                ReadbackPool(lambda: gpu.create_buffer(size=size,
                                                       usage=usage.MAP_READ | usage.COPY_DST)))

    def read_words(self, buffer: Any) -> np.ndarray:
        """The first four words of `buffer` (the peak's, the loop limit's), read back."""
        encoder = self.device.device.create_command_encoder()
        encoder.copy_buffer_to_buffer(buffer, 0, self._words_readback, 0, 16)
        self.device.queue.submit([encoder.finish()])
        self._words_readback.map_sync(self.wgpu.MapMode.READ)
        try:
            return np.frombuffer(self._words_readback.read_mapped(copy=False), np.uint32).copy()
        finally:
            self._words_readback.unmap()

    # ----- bind groups

    def buffer_group(self, kept: KeptByIdentity[Any], group: str, group_layout: Any,
                     resources: dict[str, dict[str, Any]]) -> Any:
        """The bind group `group` of these buffers, kept while the very same buffers are
        bound (the light and material buffers are replaced when they grow). The buffers are
        kept with it: a bind group holds no Python reference to them, and a buffer that died
        could leave its id to a new one, which would find the old group."""
        buffers = tuple(resource["buffer"] for resource in resources.values())
        return kept.get(buffers, None, lambda: self.device.device.create_bind_group(
            layout=group_layout, entries=group_entries(group, resources)))

    def scene_group(self, positions: Any, indices: Any, colours: Any, uvs: Any) -> Any:
        """Group 0 of the render pass, with `colours` and `uvs` for the vertices the draw
        indexes."""
        return self.buffer_group(self._scene_groups, "scene", self.pipelines.scene_layout, {
            "frame": {"buffer": self.frame_buffer}, "lights": {"buffer": self.lights},
            "material": {"buffer": self.materials, "offset": 0,
                         "size": layout.dtype(layout.MATERIAL).itemsize},
            "positions": {"buffer": positions}, "indices": {"buffer": indices},
            "colours": {"buffer": colours}, "uvs": {"buffer": uvs},
            "power_table": {"buffer": self.power_table},
            "solid_textures": {"buffer": self.solid_textures},
            "texture_head": {"buffer": self.texture_head}})

    def lighting_group(self) -> Any:
        """Frame, lights and materials for the output pass of deferred lighting."""
        return self.buffer_group(self._lighting_groups, "lighting", self.pipelines.lighting_layout, {
            "frame": {"buffer": self.frame_buffer}, "lights": {"buffer": self.lights},
            "materials": {"buffer": self.material_table},
            "power_table": {"buffer": self.power_table},
            "solid_textures": {"buffer": self.solid_textures},
            "texture_head": {"buffer": self.texture_head}})

    def keep_textures(self, textures: list[np.ndarray | None]) -> None:
        """Drop the bind groups of textures that none of `textures` is any more."""
        in_use = {id(texture) for texture in textures if texture is not None}
        self._textures.keep_only(lambda objects: objects[0] is None
                                 or id(objects[0]) in in_use)

    def texture_group(self, texture: np.ndarray | None) -> Any:
        """Group 2: a texture's bind group (uploaded on first use, kept while a scene uses
        it), or the 1x1 white one."""
        return self._textures.get((texture,), None, lambda: self._new_texture_group(texture))

    def _new_texture_group(self, texture: np.ndarray | None) -> Any:
        texels = texture if texture is not None else np.full((1, 1, 4), 255, np.uint8)
        height, width = texels.shape[:2]
        if max(width, height) > self.device.max_texture_side:
            raise InputError(f"a texture of {width}x{height} is larger than this device takes "
                             f"({self.device.max_texture_side} a side)")
        usage = self.wgpu.TextureUsage
        gpu_texture = self.device.device.create_texture(
            size=(width, height, 1), format="rgba8unorm",
            usage=usage.TEXTURE_BINDING | usage.COPY_DST)
        self.device.queue.write_texture({"texture": gpu_texture}, np.ascontiguousarray(texels),
                                        {"bytes_per_row": 4 * width, "rows_per_image": height},
                                        (width, height, 1))
        return self.device.device.create_bind_group(
            layout=self.pipelines.texture_layout,
            entries=group_entries("texture", {"texture": gpu_texture.create_view(),
                                              "sampler": self._sampler}))
