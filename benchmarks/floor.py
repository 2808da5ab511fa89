"""The floors that wgshade's frame times are measured against, in raw wgpu-py.

A minimal Blinn-Phong draw (the scene's lights, by default one point and one directional light,
each light's term straight code; back-face culling, depth buffer, rgba8 target, copy to a mapped
buffer, numpy readback), the same with the first floor's loop over lights, and a full-screen
triangle with readback. No wgshade code is used here.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import wgpu

# The light of the benchmark scene: (x, y, z, w) with w 1 for a point light's position, 0 for
# a directional light's direction towards the light; and its colour.
FloorLight = tuple[tuple[float, float, float, float], tuple[float, float, float]]
BENCH_LIGHTS: list[FloorLight] = [((3.0, 4.0, 5.0, 1.0), (1.0, 1.0, 1.0)),
                                  ((-1.0, 1.0, 0.5, 0.0), (1.0, 1.0, 1.0))]

VERTEX = """
struct U { view_proj: mat4x4f, eye: vec4f, lights: array<vec4f, LIGHTS>, colours: array<vec4f, LIGHTS> }
@group(0) @binding(0) var<uniform> u: U;
struct VOut { @builtin(position) clip: vec4f, @location(0) world: vec3f, @location(1) normal: vec3f }
@vertex fn vs(@location(0) p: vec3f, @location(1) n: vec3f) -> VOut {
    return VOut(u.view_proj * vec4f(p, 1.0), p, n);
}
fn blinn(n: vec3f, view: vec3f, l: vec3f, colour: vec3f) -> vec3f {
    let d = max(dot(n, l), 0.0);
    let s = select(0.0, pow(max(dot(n, normalize(l + view)), 0.0), 30.0), d > 0.0);
    return colour * (vec3f(0.7) * d + vec3f(0.5) * s);
}
"""


def blinn_shader(lights: list[FloorLight], unrolled: bool = True) -> str:
    """Blinn-Phong in the fragment shader. Unrolled: each light's term is straight code, its
    kind known when the shader is written (the floor wgshade's frames are measured against).
    Not unrolled: the first floor's loop, which picks each light's vector by a branch on its
    index (point lights first), which llvmpipe runs two to three times slower."""
    lines = ["@fragment fn fs(v: VOut) -> @location(0) vec4f {",
             "    let n = normalize(v.normal);",
             "    let view = normalize(u.eye.xyz - v.world);",
             "    var c = vec3f(0.05);"]
    if unrolled:
        for index, ((*_, w), _) in enumerate(lights):
            vector = (f"normalize(u.lights[{index}].xyz - v.world)" if w else
                      f"u.lights[{index}].xyz")
            lines.append(f"    c += blinn(n, view, {vector}, u.colours[{index}].rgb);")
    else:
        points = sum(1 for (*_, w), _ in lights if w)
        lines += [f"    for (var i = 0; i < {len(lights)}; i++) {{",
                  "        var l = u.lights[i].xyz;",
                  f"        if (i < {points}) {{ l = normalize(u.lights[i].xyz - v.world); }}",
                  "        c += blinn(n, view, l, u.colours[i].rgb);",
                  "    }"]
    lines += ["    return vec4f(c, 1.0);", "}"]
    return VERTEX.replace("LIGHTS", str(len(lights))) + "\n".join(lines) + "\n"


FULLSCREEN = """
@vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    let uv = vec2f(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4f(uv * 2.0 - 1.0, 0.5, 1.0);
}
@fragment fn fs(@builtin(position) p: vec4f) -> @location(0) vec4f {
    return vec4f(p.x / 1024.0, p.y / 1024.0, 0.5, 1.0);
}
"""


class Floor:
    def __init__(self, device: object, vertices: np.ndarray, faces: np.ndarray,
                 normals: np.ndarray, view_proj: np.ndarray, eye: np.ndarray,
                 width: int, height: int, lights: list[FloorLight] | None = None,
                 unrolled: bool = True) -> None:
        self.device, self.width, self.height = device, width, height
        lights = BENCH_LIGHTS if lights is None else lights
        if not unrolled:   # the loop takes point lights first
            lights = sorted(lights, key=lambda light: -light[0][3])
        usage = wgpu.BufferUsage
        self.vbuf = device.create_buffer_with_data(data=vertices.astype(np.float32), usage=usage.VERTEX)
        self.nbuf = device.create_buffer_with_data(data=normals.astype(np.float32), usage=usage.VERTEX)
        self.ibuf = device.create_buffer_with_data(data=faces.astype(np.uint32), usage=usage.INDEX)
        self.count = faces.size
        uniform = np.zeros(20 + 8 * len(lights), np.float32)
        uniform[:16] = view_proj.T.ravel()
        uniform[16:19] = eye
        for index, (vector, colour) in enumerate(lights):
            vector = np.array(vector, np.float64)
            if not vector[3]:
                vector[:3] /= np.linalg.norm(vector[:3])
            uniform[20 + 4 * index:24 + 4 * index] = vector
            uniform[20 + 4 * (len(lights) + index):23 + 4 * (len(lights) + index)] = colour
        self.ubuf = device.create_buffer_with_data(data=uniform, usage=usage.UNIFORM)
        self.color = device.create_texture(size=(width, height, 1), format="rgba8unorm",
                                           usage=wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.COPY_SRC)
        self.depth = device.create_texture(size=(width, height, 1), format="depth32float",
                                           usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
        self.row = (width * 4 + 255) // 256 * 256
        self.readback = device.create_buffer(size=self.row * height, usage=usage.MAP_READ | usage.COPY_DST)
        attributes = lambda loc: {"array_stride": 12, "attributes": [{"format": "float32x3", "offset": 0, "shader_location": loc}]}
        module = device.create_shader_module(code=blinn_shader(lights, unrolled))
        self.pipeline = device.create_render_pipeline(
            layout="auto", vertex={"module": module, "entry_point": "vs", "buffers": [attributes(0), attributes(1)]},
            primitive={"topology": "triangle-list", "cull_mode": "back", "front_face": "ccw"},
            depth_stencil={"format": "depth32float", "depth_write_enabled": True, "depth_compare": "less"},
            fragment={"module": module, "entry_point": "fs", "targets": [{"format": "rgba8unorm"}]})
        self.bind = device.create_bind_group(layout=self.pipeline.get_bind_group_layout(0),
                                             entries=[{"binding": 0, "resource": {"buffer": self.ubuf}}])
        fmodule = device.create_shader_module(code=FULLSCREEN)
        self.full = device.create_render_pipeline(
            layout="auto", vertex={"module": fmodule, "entry_point": "vs"},
            fragment={"module": fmodule, "entry_point": "fs", "targets": [{"format": "rgba8unorm"}]})

    def _finish(self, encoder: object) -> np.ndarray:
        encoder.copy_texture_to_buffer({"texture": self.color}, {"buffer": self.readback, "bytes_per_row": self.row},
                                       (self.width, self.height, 1))
        self.device.queue.submit([encoder.finish()])
        self.readback.map_sync(wgpu.MapMode.READ)
        data = np.frombuffer(self.readback.read_mapped(copy=False), np.uint8).reshape(self.height, self.row)
        image = data[:, :self.width * 4].reshape(self.height, self.width, 4).copy()
        self.readback.unmap()
        return image

    def blinn_frame(self) -> np.ndarray:
        encoder = self.device.create_command_encoder()
        rp = encoder.begin_render_pass(
            color_attachments=[{"view": self.color.create_view(), "clear_value": (0, 0, 0, 1), "load_op": "clear", "store_op": "store"}],
            depth_stencil_attachment={"view": self.depth.create_view(), "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "discard"})
        rp.set_pipeline(self.pipeline)
        rp.set_bind_group(0, self.bind)
        rp.set_vertex_buffer(0, self.vbuf)
        rp.set_vertex_buffer(1, self.nbuf)
        rp.set_index_buffer(self.ibuf, "uint32")
        rp.draw_indexed(self.count)
        rp.end()
        return self._finish(encoder)

    def fullscreen_frame(self) -> np.ndarray:
        encoder = self.device.create_command_encoder()
        rp = encoder.begin_render_pass(color_attachments=[{"view": self.color.create_view(), "clear_value": (0, 0, 0, 1), "load_op": "clear", "store_op": "store"}])
        rp.set_pipeline(self.full)
        rp.draw(3)
        rp.end()
        return self._finish(encoder)


def interleaved_ms(frames: dict[str, Callable[[], object]], repeats: int,
                   warmup: int = 3) -> dict[str, np.ndarray]:
    """Each frame timed once a round, in turn, for `repeats` rounds, so that the slow drifts
    of a noisy machine hit them all alike: milliseconds, one per round, by name."""
    for _ in range(warmup):
        for frame in frames.values():
            frame()
    times: dict[str, list[float]] = {name: [] for name in frames}
    for _ in range(repeats):
        for name, frame in frames.items():
            start = time.perf_counter()
            frame()
            times[name].append(1000.0 * (time.perf_counter() - start))
    return {name: np.array(values) for name, values in times.items()}


def median_ms(frame: object, repeats: int, warmup: int = 3) -> float:
    for _ in range(warmup):
        frame()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        frame()
        times.append(time.perf_counter() - start)
    return 1000.0 * float(np.median(times))
