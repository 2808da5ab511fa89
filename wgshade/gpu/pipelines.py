"""The pipelines built from the composed WGSL, cached by key: render, attribute, output and
ray-query pipelines, and the bind group layouts they share."""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

from wgshade.gpu import layout
from wgshade.gpu.bindings import layout_entries
from wgshade.gpu.composer import compose
from wgshade.gpu.layout import (
    COLOUR_FORMAT,
    DEPTH_FORMAT,
    IDS_FORMAT,
    MAX_DEFERRED_OBJECTS,
    NORMAL_FORMAT,
    PICKED_MATERIALS,
    PICTURE_FORMAT,
    SURFACE_FORMAT,
)
from wgshade.gpu.shaders import (
    LIGHTING_RUNS,
    PRIMITIVE_INDEX,
    REPEATED_LIGHTING_PIXELS,
    UNLIT_MODEL,
    Model,
    lighting_calls,
    model_substitutions,
)
from wgshade.gpu.techniques import COLOUR_OUTPUT, DEFERRED_OUTPUT, FLAT, WIREFRAME, Technique
from wgshade.trace.bvh import LEAF_SIZE

OUTPUT_WORKGROUP_SIZE = 64
# The pixels of a row each invocation of the output pass handles, by entry point and whether it
# lights: more spread an invocation's cost (about 3 ms for each million invocations on
# llvmpipe).
OUTPUT_PIXELS_PER_INVOCATION = {("to_pixels", False): 8,
                                ("reduce_peak", False): 16, ("find_covered_runs", True): 1,
                                ("size_runs_dispatch", True): 1, ("light_runs", True): 1,
                                ("colour_runs", True): 1, ("encode_runs", True): 1}
# Deferred lighting's passes in place of lighting every pixel: the covered runs of rows found
# (the others painted), their dispatch sized, and only they lit (covered_runs.wgsl); into the
# pixels, or into the lit colours where frame normalisation finds its peak (and encode_runs
# then encodes the same runs).
COVERED_RUNS = {"to_pixels": ("find_covered_runs", "size_runs_dispatch", "light_runs"),
                "colour": ("find_covered_runs", "size_runs_dispatch", "colour_runs")}
# The trace mode's hierarchies' leaves: triangles or exact shapes (shapes.wgsl); radiosity
# walks triangles alone (slots.wgsl's default).
TRACED_SLOTS = {"slots": "shapes"}
# the passes over the covered runs that light nothing: one pipeline for every model
UNLIT_RUNS = ("find_covered_runs", "size_runs_dispatch", "encode_runs")


def output_workgroups(entry_point: str, deferred: bool, width: int, height: int) -> tuple[int, int]:
    """The dispatch that covers a width x height tile, one workgroup to part of a row (for
    find_covered_runs, one invocation to each run of a row that light_runs lights and the
    run below it)."""
    if entry_point == "find_covered_runs":
        runs = math.ceil(width / OUTPUT_WORKGROUP_SIZE) * math.ceil(height / 2)
        return math.ceil(runs / OUTPUT_WORKGROUP_SIZE), 1
    if entry_point == "size_runs_dispatch":
        return 1, 1
    per_workgroup = OUTPUT_WORKGROUP_SIZE * OUTPUT_PIXELS_PER_INVOCATION[entry_point, deferred]
    return math.ceil(width / per_workgroup), height


@dataclass(frozen=True)
class Rays:
    """What the trace mode's rays must follow in a scene: light through surfaces that let it
    through (else a shadow ray stops at any hit), CSG solids (else one tree is the scene),
    exact shapes (whose pixels are primary rays from the eye, every run of the tile lit)."""

    transparent: bool = False
    solids: bool = False
    shape_kinds: int = 0   # bit k: the scene has exact shapes of kind k (SHAPE_KINDS)
    solid_arrays: tuple[int, int] = (1, 1)   # wgshade.trace.scene.solid_arrays
    eye_rays: bool = False   # each pixel's first ray cast from the eye (shapes, a lens)
    # the lights lit a group a pass (trace.wgsl's light_group), where one pass with all of
    # them ran past llvmpipe's loop limit
    grouped: bool = False


def solid_array_sizes(solid_arrays: tuple[int, int]) -> dict[str, str]:
    """solids.wgsl's array sizes (Rays.solid_arrays) as the composer substitutes them."""
    return {"SOLID_OPERATIONS": str(solid_arrays[0]), "MET_OPERANDS": str(solid_arrays[1])}


@dataclass(frozen=True)
class PipelineKey:
    """Everything that changes a render pipeline's code."""

    technique: Technique
    cull: bool
    model: Model | None   # None where the render pass does not light
    stage: str = "main"   # the wire frame's second stage: "bands"
    all_edges: bool = False
    coloured: bool = False  # the scene has vertex colours: load_colour() reads them
    textured: bool = False  # the scene has textures: load_uv() and texture_colour() read them
    # each pixel's object and face: "target", into a second target (the primitive's index);
    # "surface", deferred Phong's, into the surface target's index (surface_faces.wgsl)
    ids: str = ""
    picture: bool = False   # into the picture's own target (PICTURE_FORMAT)


# Pipelines kept, the most recently used: each scene's light kinds are compiled in, so a
# process that renders many different scenes would otherwise grow without bound.
RENDER_PIPELINES_KEPT = 48
OUTPUT_PIPELINES_KEPT = 48


class _LeastRecentlyUsed(OrderedDict):  # type: ignore[type-arg]
    def __init__(self, capacity: int) -> None:
        super().__init__()
        self.capacity = capacity

    def get_or_build(self, key: Any, build: Any) -> Any:
        if key in self:
            self.move_to_end(key)
            return self[key]
        value = self[key] = build(key)
        while len(self) > self.capacity:
            self.popitem(last=False)
        return value


class PipelineCache:
    """Builds each render pipeline and each variant of the output pass on first use."""

    def __init__(self, device: Any) -> None:
        import wgpu

        self._wgpu = wgpu
        self.device = device
        def made(group: str, names: tuple[str, ...] | None = None, source: str = "") -> Any:
            return device.create_bind_group_layout(entries=layout_entries(
                group, names, {"source": source} if source else None))

        self.scene_layout = made("scene")
        # Group 2 of every lit render pipeline: the drawn object's texture (1x1 white where
        # it has none; read only by the pipelines of scenes with textures).
        self.texture_layout = made("texture")
        self.empty_layout = device.create_bind_group_layout(entries=[])
        # The output pass's group 0, by whether it lights (the deferred source) or not, and
        # whether it records objects, faces and depth (surface_faces.wgsl).
        plain = ("output", "source", "pixels", "peak")
        deferred = plain + ("depth", "lit_colours", "covered_runs", "edge_sampler")
        self.output_layouts = {(False, False): made("output", plain, COLOUR_FORMAT),
                               (True, False): made("output", deferred, SURFACE_FORMAT),
                               (True, True): made("output", deferred + ("recorded",),
                                                  SURFACE_FORMAT)}
        self.lighting_layout = made("lighting")
        self.polygon_layout = made("polygons")
        self.edge_layout = made("edges")
        self.trace_layout = made("trace")
        self.light_group_layout = made("light_group")
        self.query_layout = made("query")
        self._queries = _LeastRecentlyUsed(4)
        self._render = _LeastRecentlyUsed(RENDER_PIPELINES_KEPT)
        self._output = _LeastRecentlyUsed(OUTPUT_PIPELINES_KEPT)
        self._attributes: dict[tuple[bool, bool, str], Any] = {}

    def render(self, key: PipelineKey) -> Any:
        return self._render.get_or_build(key, self._build_render)

    def _build_render(self, key: PipelineKey) -> Any:
        wgpu = self._wgpu
        technique = key.technique
        lit_in_vertex_stage = technique.lit == "vertex"
        modules = technique.modules
        if technique is not WIREFRAME:
            modules += ("fragment", "fragment_ids") if key.ids == "target" else ("fragment",)
        # (the textured interstage struct only where a texture is drawn)
        choices = {"lit": "lit_texture" if key.textured else "lit_colour"}
        code = (PRIMITIVE_INDEX if key.ids == "target" else "") + compose(modules, {
            "STRUCTS": layout.wgsl_structs(layout.RENDER_STRUCTS),
            "INTERPOLATE": ("@interpolate(flat)" if technique is FLAT
                            else "@interpolate(perspective)"),
            "VARYINGS": technique.varyings,
            "SHADED": "vec4u" if technique.deferred else "vec4f",
            **model_substitutions(key.model, per_vertex=lit_in_vertex_stage),
        }, choices)
        module = self.device.create_shader_module(label=f"wgshade {technique.name}", code=code)
        vertex_constants: dict[str, float] = {}
        fragment_constants: dict[str, float] = {}
        if lit_in_vertex_stage:
            vertex_constants["TWO_SIDED"] = 0 if key.cull else 1
        if key.model is not None:
            stage = vertex_constants if lit_in_vertex_stage else fragment_constants
            stage.update(key.model.constants())
            vertex_constants["COLOURED"] = 1 if key.coloured else 0
            vertex_constants["TEXTURED"] = fragment_constants["TEXTURED"] = \
                1 if key.textured else 0

        def attributes(stride: int, *locations: int) -> dict[str, Any]:
            return {"array_stride": stride, "step_mode": wgpu.VertexStepMode.vertex,
                    "attributes": [{"format": wgpu.VertexFormat.float32x3, "offset": 12 * k,
                                    "shader_location": location}
                                   for k, location in enumerate(locations)]}

        buffers = []
        if technique.vertices == "provoking":  # positions; the provoked face's centroid, normal
            buffers = [attributes(12, 0), attributes(24, 1, 2)]
        elif technique.vertices == "indexed":  # positions; vertex normals
            buffers = [attributes(12, 0), attributes(12, 1)]
        elif technique is WIREFRAME and key.stage != "bands":  # each face's own corners
            buffers = [attributes(12, 0), {"array_stride": 4,
                                           "step_mode": wgpu.VertexStepMode.vertex,
                                           "attributes": [{"format": wgpu.VertexFormat.uint32,
                                                           "offset": 0, "shader_location": 1}]}]
        if key.ids == "surface":   # flat mode's positions; vertex normals; faces
            buffers = [attributes(12, 0), attributes(12, 1),
                       {"array_stride": 4, "step_mode": wgpu.VertexStepMode.vertex,
                        "attributes": [{"format": wgpu.VertexFormat.uint32, "offset": 0,
                                        "shader_location": 2}]}]
        groups = [self.scene_layout]
        if technique.vertices == "pulled":
            groups.append(self.polygon_layout)
        elif technique is WIREFRAME:
            groups.append(self.edge_layout)
            fragment_constants["ALL_EDGES"] = 1 if key.all_edges else 0
            if key.stage != "bands":
                fragment_constants["PICTURE"] = 1 if key.picture else 0
        else:
            groups.append(self.empty_layout)
        if technique is not WIREFRAME:
            groups.append(self.texture_layout)
        # Reversed depth: 1 at the near plane, 0 at infinity, so nearer is greater.
        depth_stencil: dict[str, Any] = {"format": DEPTH_FORMAT, "depth_write_enabled": True,
                                         "depth_compare": wgpu.CompareFunction.greater}
        entry_points = {"surface": ("vs_faces", "fs_faces"),
                        "target": ("vs_main", "fs_ids")}.get(key.ids, ("vs_main", "fs_main"))
        targets = [{"format": PICTURE_FORMAT if key.picture else technique.target_format}] + (
            [{"format": IDS_FORMAT}] if key.ids == "target" else [])
        if technique is WIREFRAME and key.all_edges:
            depth_stencil.update(depth_write_enabled=False,
                                 depth_compare=wgpu.CompareFunction.always)
        if key.stage == "bands":
            entry_points = ("band_vertex", "band_fragment")
            depth_stencil.update(depth_write_enabled=False,
                                 depth_compare=(wgpu.CompareFunction.always if key.all_edges
                                                else wgpu.CompareFunction.greater_equal))
        return self.device.create_render_pipeline(
            label=f"wgshade {technique.name} {key.stage}",
            layout=self.device.create_pipeline_layout(bind_group_layouts=groups),
            vertex={"module": module, "entry_point": entry_points[0], "buffers": buffers,
                    "constants": vertex_constants},
            primitive={"topology": wgpu.PrimitiveTopology.triangle_list,
                       "front_face": wgpu.FrontFace.ccw,
                       "cull_mode": wgpu.CullMode.back if key.cull else wgpu.CullMode.none},
            depth_stencil=depth_stencil,
            multisample={"count": 1},
            fragment={"module": module, "entry_point": entry_points[1], "targets": targets,
                      "constants": fragment_constants},
        )

    def attributes(self, cull: bool, smooth: bool, targets: str) -> Any:
        """The attribute pass's pipeline: `targets` "depth" (depth alone), "ids" (object and
        face indices) or "surface" (the indices and the shaded normals: `smooth`, vertex
        normals interpolated; else flat mode's provoking vertices, each face's own)."""
        key = (cull, smooth, targets)
        if key not in self._attributes:
            self._attributes[key] = self._build_attributes(*key)
        return self._attributes[key]

    def _build_attributes(self, cull: bool, smooth: bool, targets: str) -> Any:
        wgpu = self._wgpu
        code = PRIMITIVE_INDEX + compose(("attributes",), {
            "STRUCTS": layout.wgsl_structs(layout.RENDER_STRUCTS),
            "INTERPOLATE": "@interpolate(perspective)" if smooth else "@interpolate(flat)",
            **model_substitutions(None)})
        module = self.device.create_shader_module(label="wgshade attributes", code=code)
        fragment = None
        if targets != "depth":
            formats = [IDS_FORMAT] + ([NORMAL_FORMAT] if targets == "surface" else [])
            fragment = {"module": module, "entry_point": f"fs_{targets}",
                        "targets": [{"format": f} for f in formats]}

        def vertex_buffer(stride: int, location: int, offset: int = 0) -> dict[str, Any]:
            return {"array_stride": stride, "step_mode": wgpu.VertexStepMode.vertex,
                    "attributes": [{"format": wgpu.VertexFormat.float32x3, "offset": offset,
                                    "shader_location": location}]}

        # positions; vertex normals, or flat mode's (centroid, normal) of the provoked face
        normals = vertex_buffer(12, 1) if smooth else vertex_buffer(24, 1, 12)
        return self.device.create_render_pipeline(
            label=f"wgshade attributes {targets}",
            layout=self.device.create_pipeline_layout(bind_group_layouts=[self.scene_layout]),
            vertex={"module": module, "entry_point": "vs_main",
                    "buffers": [vertex_buffer(12, 0), normals]},
            primitive={"topology": wgpu.PrimitiveTopology.triangle_list,
                       "front_face": wgpu.FrontFace.ccw,
                       "cull_mode": wgpu.CullMode.back if cull else wgpu.CullMode.none},
            depth_stencil={"format": DEPTH_FORMAT, "depth_write_enabled": True,
                           "depth_compare": wgpu.CompareFunction.greater},
            multisample={"count": 1},
            fragment=fragment,
        )

    def ray_query(self, entry_point: str, solids: bool, shape_kinds: int,
                  solid_arrays: tuple[int, int]) -> Any:
        """The pass that casts rays on request (wgsl/trace/ray_queries.wgsl): `nearest_hits` or
        `any_hits`, through the trace mode's hierarchies, following CSG solids (with arrays
        `solid_arrays` in size) and meeting exact shapes where the scene has them."""
        return self._queries.get_or_build((entry_point, solids, shape_kinds, solid_arrays),
                                          self._build_ray_query)

    def _build_ray_query(self, key: tuple[str, bool, int, tuple[int, int]]) -> Any:
        entry_point, solids, shape_kinds, solid_arrays = key
        code = compose(("ray_queries",), {"LEAF_SIZE": str(LEAF_SIZE),
                                          **solid_array_sizes(solid_arrays)}, TRACED_SLOTS)
        module = self.device.create_shader_module(label="wgshade ray queries", code=code)
        return self.device.create_compute_pipeline(
            label=f"wgshade ray queries {key}",
            layout=self.device.create_pipeline_layout(bind_group_layouts=[
                self.query_layout, self.empty_layout, self.trace_layout]),
            compute={"module": module, "entry_point": entry_point,
                     "constants": {"SOLIDS": 1 if solids else 0,
                                   "SHAPE_KINDS": shape_kinds}})

    def output(self, entry_point: str, normalise_mode: int, apply_gamma: bool,
               model: Model | None = None, material_count: int = 1,
               faces: bool = False, rays: Rays | None = None, quads: bool = False) -> Any:
        """The output pass; with a `model` it lights each pixel from the deferred surface,
        whose objects have `material_count` materials, with `faces` (the surface holds
        faces, not objects) it records objects, faces and depth, and with `rays` it casts
        the trace mode's rays; without, it reads the colour target. `quads`: the tile's
        rows are whole quads of pixels (its width a multiple of 4), which the passes over
        the covered runs that light nothing write 4 at a time."""
        if entry_point in UNLIT_RUNS:
            # (a traced scene with exact shapes lists every run: its rays from the eye may
            # meet a shape where the raster pass drew nothing)
            # (and one with an atmosphere, whose background each pixel's ray sees through it)
            every_run = (rays is not None and rays.eye_rays) or (model is not None
                                                                 and model.atmosphere)
            key = (entry_point, normalise_mode, apply_gamma, UNLIT_MODEL, 1, faces,
                   every_run, quads, OUTPUT_PIXELS_PER_INVOCATION[entry_point, True])
            return self._output.get_or_build(key, self._build_output)
        traced = rays is not None
        # Beyond the materials picked by selects, every count reads the array alike.
        material_count = 1 if model is None else min(material_count, PICKED_MATERIALS + 1)
        if traced:
            # Traced with one material (its loads constant-folded), the output pass crashes
            # lavapipe's shader compiler (Mesa 22.3, in the queue thread): two, one of them
            # never picked, cost a select.
            material_count = max(material_count, 2)
        key = (entry_point, normalise_mode, apply_gamma, model, material_count, faces,
               rays if model is not None else None, False)
        pixels = OUTPUT_PIXELS_PER_INVOCATION[entry_point, model is not None]
        # asked for before: one of its variants is kept
        if entry_point in LIGHTING_RUNS and not traced and any(
                key + (variant,) in self._output
                for variant in (pixels, REPEATED_LIGHTING_PIXELS)):
            pixels = REPEATED_LIGHTING_PIXELS
        return self._output.get_or_build(key + (pixels,), self._build_output)

    def _build_output(self, key: tuple[str, int, bool, Model | None, int, bool,
                                       Rays | bool | None, bool, int]) -> Any:
        # (`rays`: the traced pass's Rays; for the passes that light nothing, every_run)
        (entry_point, normalise_mode, apply_gamma, model, material_count, faces, rays,
         quads, pixels) = key
        traced = isinstance(rays, Rays)
        if model is None:
            code = compose(COLOUR_OUTPUT,
                           {"STRUCTS": layout.wgsl_structs(layout.OUTPUT_STRUCTS)})
            groups = [self.output_layouts[False, False]]
        else:
            choices = {"surface_ids": "surface_faces" if faces else "surface_objects",
                       "pixel_runs": "pixel_quads" if quads else "pixel_words",
                       "rays": "trace" if traced else "untraced",
                       **(TRACED_SLOTS if traced else {})}
            code = compose(DEFERRED_OUTPUT, {
                "LEAF_SIZE": str(LEAF_SIZE),
                **solid_array_sizes(rays.solid_arrays if traced else (1, 1)),
                "STRUCTS": layout.wgsl_structs({**layout.RENDER_STRUCTS,
                                                **layout.OUTPUT_STRUCTS}),
                "MATERIAL_COUNT": str(material_count),
                "MATERIAL_CAPACITY": str(MAX_DEFERRED_OBJECTS),
                "PICKED_MATERIALS": str(PICKED_MATERIALS),
                **lighting_calls(entry_point, pixels),
                **model_substitutions(model, grouped=isinstance(rays, Rays) and rays.grouped)},
                choices)
            groups = [self.output_layouts[True, faces], self.lighting_layout] + (
                [self.trace_layout, self.light_group_layout] if traced else [])
        module = self.device.create_shader_module(label="wgshade output", code=code)
        constants = {"NORMALISE_MODE": normalise_mode,
                     "APPLY_GAMMA": 1 if apply_gamma else 0,
                     "WORKGROUP_SIZE": OUTPUT_WORKGROUP_SIZE,
                     "PIXELS_PER_INVOCATION": pixels}
        if model is not None:
            constants.update(model.constants())
        if rays is True:
            constants["EVERY_RUN"] = 1
        if isinstance(rays, Rays):
            constants["TRANSPARENT"] = 1 if rays.transparent else 0
            constants["SOLIDS"] = 1 if rays.solids else 0
            constants["SHAPE_KINDS"] = rays.shape_kinds
            constants["EYE_RAYS"] = 1 if rays.eye_rays else 0
            constants["LIGHTS_IN_GROUPS"] = 1 if rays.grouped else 0
            constants["CONSTANT_HALFWAY"] = 0   # reflected rays see along their own V
        return self.device.create_compute_pipeline(
            label=f"wgshade output {key}",
            layout=self.device.create_pipeline_layout(bind_group_layouts=groups),
            compute={"module": module, "entry_point": entry_point, "constants": constants},
        )
