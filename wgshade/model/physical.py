"""The physical model's hemisphere: its directional albedo, integrated on the device.

directional_albedo() runs wgsl/model/albedo.wgsl, which integrates the very physical_term() that
every shading mode lights with, over the hemisphere of light directions, for a grid of view
angles and roughnesses: the white-furnace check that no setting reflects more light than it
receives, and the curves of albedo against angle and roughness.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from wgshade.gpu import layout
from wgshade.scene.errors import InputError
from wgshade.scene.materials import Material
from wgshade.scene.options import FRESNEL_MODELS

ALBEDO_STEPS = (256, 256)   # theta (0 to 90 degrees) and phi (0 to 360) midpoints


def directional_albedo(material: Material, view_angles: Sequence[float],
                       roughnesses: Sequence[float], fresnel: str = "exact",
                       steps: tuple[int, int] = ALBEDO_STEPS, device: object = None
                       ) -> np.ndarray:
    """(len(roughnesses), len(view_angles), 3): the share of a uniform unit radiance from the
    hemisphere that the surface reflects towards each view angle (degrees from the normal),
    per channel, at each roughness; the material's diffuse colour, index or conductor as
    the physical model lights it."""
    import wgpu

    from wgshade.gpu.bindings import group_entries
    from wgshade.gpu.composer import compose
    from wgshade.gpu.device import get_device

    if fresnel not in FRESNEL_MODELS:
        raise InputError(f"fresnel must be one of {', '.join(FRESNEL_MODELS)}, got {fresnel!r}")
    angles = np.radians(np.asarray(view_angles, np.float32))
    rough = np.asarray(roughnesses, np.float32)
    if not len(angles) or not len(rough) or angles.min() < 0 or angles.max() >= np.pi / 2:
        raise InputError("view angles must be from 0 up to (not including) 90 degrees")
    for value in rough:
        Material(roughness=float(value))   # checks the range
    device = device or get_device()
    gpu = device.device
    code = compose(("albedo",), {"STRUCTS": layout.wgsl_structs(
        {"Material": layout.MATERIAL})})
    pipeline = gpu.create_compute_pipeline(
        layout="auto", compute={"module": gpu.create_shader_module(code=code),
                                "entry_point": "directional_albedo",
                                "constants": {"FRESNEL_SCHLICK": int(fresnel == "schlick")}})
    n, k = material.complex_index()
    parameters = np.zeros(16, np.float32)
    parameters[0:3], parameters[4:7] = n, k
    parameters[7] = float(material.conductor is not None)
    parameters[8:11] = material.diffuse
    counts = np.array([len(angles), len(rough), *steps], np.uint32)
    uniform = np.concatenate([parameters[:12].view(np.uint32), counts])
    usage = wgpu.BufferUsage
    buffers = [gpu.create_buffer_with_data(data=uniform, usage=usage.UNIFORM),
               gpu.create_buffer_with_data(data=angles, usage=usage.STORAGE),
               gpu.create_buffer_with_data(data=rough, usage=usage.STORAGE)]
    size = len(angles) * len(rough) * 16
    out = gpu.create_buffer(size=size, usage=usage.STORAGE | usage.COPY_SRC)
    readback = gpu.create_buffer(size=size, usage=usage.MAP_READ | usage.COPY_DST)
    group = gpu.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=group_entries(
        "albedo", {name: {"buffer": buffer} for name, buffer in zip(
            ("albedo", "view_angles", "roughnesses", "reflected"), buffers + [out])}))
    with device.lock:
        encoder = gpu.create_command_encoder()
        compute = encoder.begin_compute_pass()
        compute.set_pipeline(pipeline)
        compute.set_bind_group(0, group)
        compute.dispatch_workgroups(-(-len(angles) // 8), -(-len(rough) // 8))
        compute.end()
        encoder.copy_buffer_to_buffer(out, 0, readback, 0, size)
        device.queue.submit([encoder.finish()])
        readback.map_sync(wgpu.MapMode.READ)
        try:
            values = np.frombuffer(readback.read_mapped(copy=False), np.float32).copy()
        finally:
            readback.unmap()
    return values.reshape(len(rough), len(angles), 4)[..., :3].astype(np.float64)
