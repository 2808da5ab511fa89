"""Every bind group's bindings, declared once: each binding's name and kind, numbered in order.

WGSL reads the numbers as placeholders, `@group({{trace}}) @binding({{trace.nodes}})`; the
bind group layouts and the bind groups are made from the same declaration by name
(layout_entries, group_entries), so no number is written twice.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from wgshade.gpu import layout

# The kinds of binding: a buffer's type, or a texture's or sampler's.
UNIFORM, DYNAMIC_MATERIAL = "uniform", "dynamic-material"
READ_ONLY, STORAGE = "read-only-storage", "storage"
STORAGE_TEXTURE, FLOAT_TEXTURE, DEPTH_TEXTURE = "storage-texture", "float-texture", "depth-texture"
FILTERING_SAMPLER, NON_FILTERING_SAMPLER = "filtering-sampler", "non-filtering-sampler"


@dataclass(frozen=True)
class BindGroup:
    index: int                                # its @group in every shader that binds it
    stages: str                               # "render", "fragment" or "compute"
    bindings: tuple[tuple[str, str], ...]     # (name, kind), numbered from 0 in this order

    def number(self, name: str) -> int:
        for number, (binding, _) in enumerate(self.bindings):
            if binding == name:
                return number
        raise KeyError(f"no binding '{name}'")


BIND_GROUPS: dict[str, BindGroup] = {
    # The render pass: the frame, the lights, the drawn object's material (at a dynamic
    # offset), the scene's vertices and faces, the tabulated powers, the noise's tables and
    # the solid textures (common.wgsl).
    "scene": BindGroup(0, "render", (
        ("frame", UNIFORM), ("lights", UNIFORM), ("material", DYNAMIC_MATERIAL),
        ("positions", READ_ONLY), ("indices", READ_ONLY), ("colours", READ_ONLY),
        ("uvs", READ_ONLY), ("power_table", READ_ONLY), ("solid_textures", READ_ONLY),
        ("texture_head", UNIFORM))),
    # Screen-space and scan-line interpolation: vertex normals and each face's polygon corners.
    "polygons": BindGroup(1, "render", (("normals", READ_ONLY), ("polygons", READ_ONLY))),
    # The wire frame's bands along boundaries and silhouettes.
    "edges": BindGroup(1, "render", (("bands", READ_ONLY),)),
    # The drawn object's texture (1x1 white where it has none).
    "texture": BindGroup(2, "fragment", (("texture", FLOAT_TEXTURE),
                                         ("sampler", FILTERING_SAMPLER))),
    # The output pass: its uniform, its source (the colour or surface target), the pixels, the
    # peak; deferred, the depth, the lit colours, the record of objects, faces and depths, the
    # covered runs, and the sampler that gathers depths.
    "output": BindGroup(0, "compute", (
        ("output", UNIFORM), ("source", STORAGE_TEXTURE), ("pixels", STORAGE), ("peak", STORAGE),
        ("depth", DEPTH_TEXTURE), ("lit_colours", STORAGE), ("recorded", STORAGE),
        ("covered_runs", STORAGE), ("edge_sampler", NON_FILTERING_SAMPLER))),
    # Deferred lighting: the frame, the lights, every object's material, the tabulated powers,
    # the noise's tables and the solid textures (solid_textures.py).
    "lighting": BindGroup(1, "compute", (
        ("frame", UNIFORM), ("lights", UNIFORM), ("materials", UNIFORM),
        ("power_table", READ_ONLY), ("solid_textures", READ_ONLY),
        ("texture_head", UNIFORM))),
    # The trace mode's hierarchy (nodes, triangles, their faces), the scene's vertex normals,
    # corners, colours and uvs, its trees and CSG solids, and its exact shapes (bvh.wgsl,
    # trace.wgsl, solids.wgsl, shapes.wgsl).
    "trace": BindGroup(2, "compute", (
        ("nodes", READ_ONLY), ("triangles", READ_ONLY), ("slot_faces", READ_ONLY),
        ("normals", READ_ONLY), ("indices", READ_ONLY), ("colours", READ_ONLY),
        ("trees", READ_ONLY), ("solids", READ_ONLY), ("tables", READ_ONLY),
        ("shapes", READ_ONLY), ("uvs", READ_ONLY))),
    # The traced output pass's group of lights, the count of pixels whose loops were cut
    # short, the sums of the groups lit so far (trace.wgsl).
    "light_group": BindGroup(3, "compute", (
        ("group", UNIFORM), ("loop_limit_hits", STORAGE), ("sums", STORAGE))),
    # Rays cast on request: the rays read, the answers written (ray_queries.wgsl).
    "query": BindGroup(0, "compute", (("rays", READ_ONLY), ("answers", STORAGE))),
    # The physical model's directional albedo (albedo.wgsl).
    "albedo": BindGroup(0, "compute", (
        ("albedo", UNIFORM), ("view_angles", READ_ONLY), ("roughnesses", READ_ONLY),
        ("reflected", STORAGE))),
    # The radiosity solver (radiosity.wgsl); it walks the "trace" group's nodes and triangles.
    "radiosity": BindGroup(0, "compute", (
        ("solve", UNIFORM), ("elements", READ_ONLY), ("radiosity", STORAGE),
        ("unshot", STORAGE), ("shots", STORAGE), ("sample_weights", READ_ONLY),
        ("rays", READ_ONLY), ("blocked", STORAGE), ("patches", READ_ONLY),
        ("factors", STORAGE), ("factored", STORAGE), ("refined", READ_ONLY),
        ("deferred", STORAGE), ("occluders", READ_ONLY), ("occluder_groups", READ_ONLY))),
}


def wgsl_numbers() -> dict[str, str]:
    """The placeholders WGSL reads: {{GROUP}} its index, {{GROUP.NAME}} a binding's number."""
    numbers = {}
    for group_name, group in BIND_GROUPS.items():
        numbers[group_name] = str(group.index)
        for number, (name, _) in enumerate(group.bindings):
            numbers[f"{group_name}.{name}"] = str(number)
    return numbers


def binding(group: str, name: str) -> int:
    return BIND_GROUPS[group].number(name)


def group_entries(group: str, resources: Mapping[str, Any]) -> list[dict[str, Any]]:
    """A bind group's entries: each resource at its binding's number."""
    declared = BIND_GROUPS[group]
    return [{"binding": declared.number(name), "resource": resource}
            for name, resource in resources.items()]


def layout_entries(group: str, names: Iterable[str] | None = None,
                   formats: Mapping[str, str] | None = None) -> list[dict[str, Any]]:
    """A bind group layout's entries: the group's bindings (or only `names`), storage textures
    in their `formats`."""
    import wgpu

    declared = BIND_GROUPS[group]
    wanted = set(names) if names is not None else {name for name, _ in declared.bindings}
    stages = {"render": wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT,
              "fragment": wgpu.ShaderStage.FRAGMENT,
              "compute": wgpu.ShaderStage.COMPUTE}[declared.stages]
    kinds: dict[str, dict[str, Any]] = {
        UNIFORM: {"buffer": {"type": wgpu.BufferBindingType.uniform}},
        DYNAMIC_MATERIAL: {"buffer": {"type": wgpu.BufferBindingType.uniform,
                                      "has_dynamic_offset": True,
                                      "min_binding_size": layout.dtype(layout.MATERIAL).itemsize}},
        READ_ONLY: {"buffer": {"type": wgpu.BufferBindingType.read_only_storage}},
        STORAGE: {"buffer": {"type": wgpu.BufferBindingType.storage}},
        FLOAT_TEXTURE: {"texture": {"sample_type": wgpu.TextureSampleType.float}},
        DEPTH_TEXTURE: {"texture": {"sample_type": wgpu.TextureSampleType.depth}},
        FILTERING_SAMPLER: {"sampler": {"type": wgpu.SamplerBindingType.filtering}},
        NON_FILTERING_SAMPLER: {"sampler": {"type": wgpu.SamplerBindingType.non_filtering}},
    }
    entries = []
    for number, (name, kind) in enumerate(declared.bindings):
        if name not in wanted:
            continue
        if kind == STORAGE_TEXTURE:
            assert formats is not None and name in formats, f"{group}.{name} needs a format"
            resource: dict[str, Any] = {"storage_texture": {
                "access": wgpu.StorageTextureAccess.read_only, "format": formats[name]}}
        else:
            resource = kinds[kind]
        entries.append({"binding": number, "visibility": stages, **resource})
    return entries
