"""GPU buffer layouts, declared once (numpy dtypes and the WGSL structs are both made from here),
the render targets' formats and the limits of bindings."""

from __future__ import annotations

import functools

import numpy as np

# WGSL type -> (numpy field shape, size in bytes, alignment in bytes)
_TYPES: dict[str, tuple[tuple[str, tuple[int, ...]], int, int]] = {
    "f32": (("<f4", ()), 4, 4),
    "u32": (("<u4", ()), 4, 4),
    "vec4f": (("<f4", (4,)), 16, 16),
    "vec4u": (("<u4", (4,)), 16, 16),
    "mat4x4f": (("<f4", (4, 4)), 64, 16),
    "array<vec4f, 16>": (("<f4", (16, 4)), 256, 16),
}

Fields = tuple[tuple[str, str], ...]

FRAME: Fields = (
    ("view_proj", "mat4x4f"),      # column-major: store the transpose of the numpy matrix
    ("pixel_to_world", "mat4x4f"),  # (x, y in the whole image's pixels, depth, 1) -> world
    ("eye", "vec4f"),
    ("view_direction", "vec4f"),   # unit vector towards the eye, for a viewer at infinity
    ("ambient", "vec4f"),          # Ia, the global ambient light
    ("wire", "vec4f"),             # wire-frame colour, line width in pixels
    ("viewport", "vec4f"),         # the target's width and height, its origin in the image
    ("light_limit", "f32"),        # 1/m: each light's share under normalise=clamp
    ("ray_offset", "f32"),         # trace: what every ray's offset adds (offset_at)
    ("orthographic", "f32"),       # 1 for an orthographic camera: its rays are parallel
    ("ray_tree", "vec4f"),         # trace: the cutoff per channel, w: maxdepth
    ("background", "vec4f"),       # the wire frame's interiors, drawn into the picture
    # the target's pixels (x0, y0, x1, y1, ends excluded) that anything drawn can cover: the
    # screen rectangle round the objects' bounds (drawn_rectangle)
    ("drawn", "vec4u"),
    # trace: depth of field, this sample's point of the lens less the eye, w: the focal
    # distance along a pinhole ray (0 for a pinhole)
    ("lens", "vec4f"),
    # trace: this sample's point of the unit square (-1 to 1 each way), Rayshade's sample
    # number: where on an extended light its shadow rays aim
    ("sample_point", "vec4f"),
    # Rayshade's atmosphere (atmosphere.wgsl): x its effects' count, y the air's index of
    # refraction; the effects, EFFECT_FLOATS each (wgshade/scene/atmosphere.py, packed)
    ("atmosphere", "vec4f"),
    ("effects", "array<vec4f, 16>"),
    ("world_origin", "vec4f"),     # the world's point at the frame's origin (its coordinates')
)

LIGHT: Fields = (
    ("position", "vec4f"),         # w: the kind (LIGHT_KINDS); xyz: the point, or the unit
                                   # vector towards a light at infinity
    ("colour", "vec4f"),
    ("attenuation", "vec4f"),      # c1, c2, c3; w: an extended light's radius (trace)      # c1, c2, c3
    ("spot", "vec4f"),             # a spot light's unit axis, w: its power
    ("cone", "vec4f"),             # cos(outer), cos(inner) of a spot light's cone; z: 1 where
                                   # the light casts shadows (trace)
    ("halfway", "vec4f"),          # a light at infinity's H for the viewer at infinity
)

MATERIAL: Fields = (
    ("ambient", "vec4f"),
    ("diffuse", "vec4f"),
    ("specular", "vec4f"),         # w = specular power
    ("surface", "vec4f"),          # trace: 1 where it can be in shadow, reflect, transp, index
    ("body", "vec4f"),             # trace: the body colour, w: extinct
    ("physical", "vec4f"),         # physical model: n per channel, w: roughness
    ("extinction", "vec4f"),       # physical model: k per channel, w: 1 for a conductor
    ("translucent", "vec4f"),      # translucency x its colour, w: stexp
    ("transmitted", "vec4f"),      # translucency x body (the transmitted highlight's colour)
)

OUTPUT: Fields = (
    ("background", "vec4f"),
    ("width", "u32"),
    ("height", "u32"),
    ("inverse_gamma", "f32"),
)

# Each object's material sits at its own offset of one buffer, aligned for dynamic offsets.
MATERIAL_STRIDE = 256

# Numbered kinds that WGSL and Python share, written into the shaders as constants.
LIGHT_KINDS: dict[str, int] = {"LIGHT_DIRECTIONAL": 0, "LIGHT_POINT": 1,
                               "LIGHT_POINT_ATTENUATED": 2, "LIGHT_SPOT": 3}
NORMALISE_MODES: dict[str, int] = {"NORMALISE_SATURATE": 0, "NORMALISE_CLAMP": 1,
                                   "NORMALISE_MAX": 2, "NORMALISE_FRAME": 3,
                                   "NORMALISE_SEQUENCE": 4}

# The solid textures' buffer (solid_textures, an array of f32; wgshade/gpu/solid_textures.py):
# Rayshade's noise tables at fixed places, then each textured object's records (a texture
# each, TEXTURE_RECORD floats), the checkers' surfaces (a Material's floats each) and the
# colour maps (256 RGBA entries each).
TEXTURE_LAYOUT: dict[str, int] = {"NOISE_HASH": 0, "NOISE_PAIRS": 4096,
                                  "NOISE_CORNERS": 4096 + 272,
                                  "TEXTURE_RECORDS": 4096 + 272 + 2 * 4096, "TEXTURE_RECORD": 36,
                                  "TEXTURE_HEAD_FLOATS": 16384}
# The buffer's first floats, which a uniform holds as well (64 KiB, the largest binding).
TEXTURE_HEAD_FLOATS = TEXTURE_LAYOUT["TEXTURE_HEAD_FLOATS"]


def normalise_mode_id(mode: str) -> int:
    return NORMALISE_MODES[f"NORMALISE_{mode.upper()}"]


def wgsl_constants(constants: dict[str, int]) -> str:
    return "\n".join(f"const {name}: u32 = {value}u;" for name, value in constants.items())


RENDER_STRUCTS: dict[str, Fields] = {"Frame": FRAME, "Light": LIGHT, "Material": MATERIAL}
OUTPUT_STRUCTS: dict[str, Fields] = {"Output": OUTPUT}


@functools.cache
def dtype(fields: Fields) -> np.dtype:
    """The numpy dtype with WGSL's offsets, its size rounded up to 16 bytes."""
    names, formats, offsets = [], [], []
    offset = 0
    for name, wgsl_type in fields:
        numpy_format, size, align = _TYPES[wgsl_type]
        offset = (offset + align - 1) // align * align
        names.append(name)
        formats.append(numpy_format)
        offsets.append(offset)
        offset += size
    itemsize = (offset + 15) // 16 * 16
    return np.dtype({"names": names, "formats": formats, "offsets": offsets,
                     "itemsize": itemsize})


def wgsl_structs(structs: dict[str, Fields]) -> str:
    """WGSL declarations of the structs, padded to the same size as their numpy dtypes."""
    blocks = []
    for struct_name, fields in structs.items():
        lines = [f"    {name}: {wgsl_type}," for name, wgsl_type in fields]
        used = dtype(fields)
        end = max(used.fields[name][1] + used.fields[name][0].itemsize for name, _ in fields)
        lines += [f"    _pad{index}: u32," for index in range((used.itemsize - end) // 4)]
        blocks.append(f"struct {struct_name} {{\n" + "\n".join(lines) + "\n}")
    return "\n\n".join(blocks)


# ----- render targets' formats, and the limits of bindings

COLOUR_FORMAT = "rgba16float"   # linear colour, from the modes lit in the render pass
# The picture itself, where nothing is left to do after the render pass: the modes drawn in
# it (not deferred Phong), saturated (each light clamped at 1/m, or not), gamma 1. The
# target saturates and rounds as normalise.wgsl's encode() does, and is copied out; no output pass.
PICTURE_FORMAT = "rgba8unorm"
# Deferred Phong's unit normal and object index (surface_texel.wgsl).
SURFACE_FORMAT = "rg32uint"
DEPTH_FORMAT = "depth32float"
# The attribute pass's targets: object and face indices (-1 for background), unit normals.
IDS_FORMAT = "rg32sint"
NORMAL_FORMAT = "rgba32float"
# A uniform binding holds at most 64 KiB: it bounds the lights, and the objects that deferred
# lighting finds materials for (a scene with more objects is lit in the render pass).
UNIFORM_BINDING_BYTES = 65536
MAX_LIGHTS = UNIFORM_BINDING_BYTES // dtype(LIGHT).itemsize
MAX_DEFERRED_OBJECTS = UNIFORM_BINDING_BYTES // dtype(MATERIAL).itemsize
# Deferred lighting picks among up to this many materials by selects between uniform loads;
# more are read by indexing (a lane-by-lane gather on llvmpipe).
PICKED_MATERIALS = 8
# Deferred Phong carries each pixel's face in its surface target (surface_faces.wgsl), for
# scenes of up to PICKED_MATERIALS objects, whose first faces its materials hold as f32: exact
# below this.
SURFACE_FACE_LIMIT = 2 ** 24
