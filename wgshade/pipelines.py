"""WGSL modules composed per shading mode, and the pipelines built from them, cached by key."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import Any

from wgshade import layout
from wgshade.resources import packaged_file

HDR_FORMAT = "rgba16float"
DEPTH_FORMAT = "depth32float"

# The modules each mode is made of, in order; every lit mode includes illumination.wgsl.
MODE_MODULES: dict[str, tuple[str, ...]] = {
    "wireframe": ("common", "wireframe"),
    "flat": ("common", "illumination", "lit_colour", "flat"),
    "gouraud": ("common", "illumination", "lit_colour", "gouraud"),
    "phong": ("common", "illumination", "phong"),
}

# Modes that draw indexed from vertex buffers; wireframe and scan-line Gouraud pull the corners
# of each face from storage buffers by vertex_index instead.
INDEXED_MODES = ("flat", "gouraud", "phong")


def is_indexed(mode: str, interpolation: str) -> bool:
    """Whether a draw reads vertex buffers through the index buffer (else it pulls corners)."""
    return mode in INDEXED_MODES and interpolation != "scanline"


# Lights live in a uniform array, which a uniform binding's 64 KiB bounds.
MAX_LIGHTS = 65536 // 48
# Up to this many lights, the sum over lights is unrolled with each light's kind built in.
UNROLLED_LIGHTS = 64


def light_capacity(light_count: int) -> int:
    """The uniform light array's length: WGSL arrays cannot be empty."""
    return max(light_count, 1)


def light_sum(light_kinds: tuple[int, ...]) -> str:
    """WGSL that adds every light's term to `intensity`, in illuminate()."""
    if len(light_kinds) <= UNROLLED_LIGHTS:
        return "\n    ".join(f"intensity += light_term(lights[{index}], {kind}u, point, normal, view);"
                              for index, kind in enumerate(light_kinds))
    return (f"for (var i = 0u; i < {len(light_kinds)}u; i++) {{\n"
            "        let light = lights[i];\n"
            "        intensity += light_term(light, u32(light.position.w), point, normal, view);\n"
            "    }")


@cache
def wgsl_source(name: str) -> str:
    """A shader module's text (shipped in the wheel, or wgsl/ in a source tree)."""
    return packaged_file("wgsl", f"{name}.wgsl").read_text()


def compose(modules: tuple[str, ...], substitutions: dict[str, str]) -> str:
    text = "\n".join(wgsl_source(module) for module in modules)
    for key, value in substitutions.items():
        text = text.replace("{{" + key + "}}", value)
    return text


@dataclass(frozen=True)
class PipelineKey:
    """Everything that changes a pipeline's code. The model's choices are WGSL overrides."""

    mode: str
    interpolation: str
    cull: bool
    all_edges: bool
    light_kinds: tuple[int, ...]   # per light: 0 directional, 1 point, 2 attenuated point
    specular: str
    power: str
    viewer: str
    clamp_lights: bool

    def model_constants(self) -> dict[str, float]:
        return {"SPECULAR_MODEL": 0 if self.specular == "phong" else 1,
                "POWER_MODEL": 0 if self.power == "exact" else 1,
                "VIEWER_INFINITE": 1 if self.viewer == "infinite" else 0,
                "CLAMP_LIGHTS": 1 if self.clamp_lights else 0}


class PipelineCache:
    """Builds each render pipeline on first use, and the output pass once."""

    def __init__(self, device: Any) -> None:
        import wgpu

        self._wgpu = wgpu
        self.device = device
        stages = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT
        uniform = {"type": wgpu.BufferBindingType.uniform}
        storage = {"type": wgpu.BufferBindingType.read_only_storage}
        self.scene_layout = device.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": stages, "buffer": uniform},
            {"binding": 1, "visibility": stages, "buffer": uniform},
            {"binding": 2, "visibility": stages,
             "buffer": {**uniform, "has_dynamic_offset": True,
                        "min_binding_size": layout.dtype(layout.MATERIAL).itemsize}},
            {"binding": 3, "visibility": stages, "buffer": storage},
            {"binding": 4, "visibility": stages, "buffer": storage},
        ])
        self.output_layout = device.create_bind_group_layout(entries=[
            {"binding": 0, "visibility": wgpu.ShaderStage.COMPUTE,
             "buffer": {"type": wgpu.BufferBindingType.uniform}},
            {"binding": 1, "visibility": wgpu.ShaderStage.COMPUTE,
             "storage_texture": {"access": wgpu.StorageTextureAccess.read_only,
                                 "format": HDR_FORMAT}},
            {"binding": 2, "visibility": wgpu.ShaderStage.COMPUTE,
             "buffer": {"type": wgpu.BufferBindingType.storage}},
            {"binding": 3, "visibility": wgpu.ShaderStage.COMPUTE,
             "buffer": {"type": wgpu.BufferBindingType.storage}},
        ])
        self.scanline_layout = device.create_bind_group_layout(entries=[
            {"binding": binding, "visibility": stages, "buffer": storage} for binding in (0, 1)])
        self._render: dict[PipelineKey, Any] = {}
        self._output: dict[tuple[str, int, bool], Any] = {}

    def render(self, key: PipelineKey) -> Any:
        if key not in self._render:
            self._render[key] = self._build_render(key)
        return self._render[key]

    def _build_render(self, key: PipelineKey) -> Any:
        wgpu = self._wgpu
        if key.mode == "flat":
            interpolate = "@interpolate(flat)"
        else:
            interpolate = ("@interpolate(linear)" if key.interpolation == "screen"
                           else "@interpolate(perspective)")
        scanline = key.mode == "gouraud" and key.interpolation == "scanline"
        modules = ("common", "illumination", "scanline") if scanline else MODE_MODULES[key.mode]
        code = compose(modules, {
            "STRUCTS": layout.wgsl_structs(layout.RENDER_STRUCTS),
            "INTERPOLATE": interpolate,
            "LIGHT_SUM": light_sum(key.light_kinds),
            "LIGHT_CAPACITY": str(light_capacity(len(key.light_kinds))),
        })
        module = self.device.create_shader_module(label=f"wgshade {key.mode}", code=code)
        vertex_constants: dict[str, float] = {}
        fragment_constants: dict[str, float] = {}
        lit_in_vertex_stage = key.mode in ("flat", "gouraud")
        if lit_in_vertex_stage:
            vertex_constants["TWO_SIDED"] = 0 if key.cull else 1
        if scanline:
            vertex_constants["TWO_SIDED"] = 0 if key.cull else 1
        if "illumination" in modules:
            stage = vertex_constants if lit_in_vertex_stage else fragment_constants
            stage.update(key.model_constants())
        if key.mode == "wireframe":
            fragment_constants["ALL_EDGES"] = 1 if key.all_edges else 0
        def attributes(stride: int, *locations: int) -> dict[str, Any]:
            return {"array_stride": stride, "step_mode": wgpu.VertexStepMode.vertex,
                    "attributes": [{"format": wgpu.VertexFormat.float32x3, "offset": 12 * k,
                                    "shader_location": location}
                                   for k, location in enumerate(locations)]}

        buffers = []
        if key.mode == "flat":  # positions; centroid and normal of the face a vertex provokes
            buffers = [attributes(12, 0), attributes(24, 1, 2)]
        elif is_indexed(key.mode, key.interpolation):  # positions; vertex normals
            buffers = [attributes(12, 0), attributes(12, 1)]
        depth_tested = not (key.mode == "wireframe" and key.all_edges)
        groups = [self.scene_layout] + ([self.scanline_layout] if scanline else [])
        pipeline_layout = self.device.create_pipeline_layout(bind_group_layouts=groups)
        return self.device.create_render_pipeline(
            label=f"wgshade {key}",
            layout=pipeline_layout,
            vertex={"module": module, "entry_point": "vs_main", "buffers": buffers,
                    "constants": vertex_constants},
            primitive={"topology": wgpu.PrimitiveTopology.triangle_list,
                       "front_face": wgpu.FrontFace.ccw,
                       "cull_mode": wgpu.CullMode.back if key.cull else wgpu.CullMode.none},
            depth_stencil={"format": DEPTH_FORMAT, "depth_write_enabled": depth_tested,
                           # reversed depth: 1 at the near plane, 0 at infinity
                           "depth_compare": (wgpu.CompareFunction.greater if depth_tested
                                             else wgpu.CompareFunction.always)},
            multisample={"count": 1},
            fragment={"module": module, "entry_point": "fs_main",
                      "targets": [{"format": HDR_FORMAT}], "constants": fragment_constants},
        )

    def output(self, entry_point: str, normalise_mode: int, apply_gamma: bool) -> Any:
        key = (entry_point, normalise_mode, apply_gamma)
        if key not in self._output:
            code = compose(("normalise",), {"STRUCTS": layout.wgsl_structs(layout.OUTPUT_STRUCTS)})
            module = self.device.create_shader_module(label="wgshade output", code=code)
            self._output[key] = self.device.create_compute_pipeline(
                label=f"wgshade output {key}",
                layout=self.device.create_pipeline_layout(bind_group_layouts=[self.output_layout]),
                compute={"module": module, "entry_point": entry_point,
                         "constants": {"NORMALISE_MODE": normalise_mode,
                                       "APPLY_GAMMA": 1 if apply_gamma else 0}},
            )
        return self._output[key]
