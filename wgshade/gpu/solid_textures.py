"""The solid textures' buffer (solid_textures, read by wgsl/model/textures.wgsl): Rayshade's
noise tables, then each textured object's textures, one record each, the checkers' and
stripes' surfaces, the colour maps, the mappings and the images, as 32-bit floats (indices
are whole floats, exact below 2^24).

A record (layout.TEXTURE_LAYOUT's TEXTURE_RECORD floats): its kind (1 + its index in
TEXTURE_KINDS), 1 where it is its object's last, where its checker's, stripe's or blotch's
surface begins, where its colour map or image begins (-1 for none); the 3 x 4 matrix that takes the
device's points (relative to the scene's origin) into its texture space, row by row; its 8
values (omega in place of h; cloud's maxval, 1 / (1 - (1 + 2h)), after them), and for a
texture with a mapping, where its mapping begins after them; the 3 x 4 matrix that takes the
device's rays where cloud reads them (SolidTexture.to_ray). A material row's transmitted.w is
where its object's records begin (0: none).

A mapping (MAPPING_FLOATS, read by wgsl/model/mappings.wgsl): (its kind's index in MAPPINGS,
the primitive's in SHAPE_KINDS or -1 for a mesh, the primitive's parameter, 0); three rows
taking the device's points into model space; three rows taking model points into the
mapping's axes, or for uv the device's points into the shape's; three rows of the shape's
placement (into primitive space); three of the linear map from primitive directions to the
world's; the texture's own transform's first two columns (how dpdu and dpdv mix); and two
rows of its inverse (u, v) -> (u, v): (r0, r1, r3, 0).

An image (read by wgsl/model/images.wgsl; one copy however many textures use it): (width,
height, channels, 1 where it has alpha), then a float a pixel, row by row from v = 0, its
bytes R + 256 G + 65536 B (G and B 0 for one channel), then with alpha a float a pixel of
its alpha byte.
"""

from __future__ import annotations

import numpy as np

from wgshade.gpu import layout
from wgshade.model.mappings import primitive_kind, primitive_point, primitive_to_world
from wgshade.model.noise import noise_tables
from wgshade.scene.errors import InputError
from wgshade.scene.objects import Scene
from wgshade.scene.shapes import Shape
from wgshade.scene.textures import (
    MAPPINGS,
    TEXTURE_KINDS,
    TEXTURE_VALUES,
    SolidTexture,
    TextureImage,
)

RECORDS = layout.TEXTURE_LAYOUT["TEXTURE_RECORDS"]
RECORD = layout.TEXTURE_LAYOUT["TEXTURE_RECORD"]
MATERIAL_FLOATS = layout.dtype(layout.MATERIAL).itemsize // 4
COLORMAP_FLOATS = 256 * 4
MAPPING_FLOATS = 68
# The buffer's floats are found by float indices, exact below 2^24.
MAX_TEXTURE_FLOATS = 1 << 24


def texture_kinds(scene: Scene) -> int:
    """Bit k set where some object has a texture of kind k + 1 (TEXTURE_KINDS' numbering)."""
    kinds = {TEXTURE_KINDS.index(texture.kind) + 1
             for obj in scene.objects for texture in obj.material.textures}
    return sum(1 << kind for kind in kinds)


def texture_starts(scene: Scene) -> list[int]:
    """Where each object's records begin (0 for an object without textures)."""
    starts, at = [], RECORDS
    for obj in scene.objects:
        count = len(obj.material.textures)
        starts.append(at if count else 0)
        at += RECORD * count
    return starts


def texture_floats(scene: Scene) -> int:
    """The length of the scene's buffer (texture_data's): its head and records, then a surface,
    colour map and mapping for each texture that has one, and each image once."""
    textures = [texture for obj in scene.objects for texture in obj.material.textures]
    images = {id(texture.image): texture.image for texture in textures
              if texture.image is not None}
    return RECORDS + sum(RECORD + MATERIAL_FLOATS * (texture.surface is not None)
                         + COLORMAP_FLOATS * (texture.colormap is not None)
                         + MAPPING_FLOATS * (texture.mapping is not None) for texture in textures
                         ) + sum(image_floats(image) for image in images.values())


def image_floats(image: TextureImage) -> int:
    """An image's floats in the buffer (image_block's)."""
    height, width = image.colours.shape[:2]
    return 4 + width * height * (1 + (image.alpha is not None))


def record_values(texture: SolidTexture) -> list[float]:
    values = list(texture.values)
    names = TEXTURE_VALUES[texture.kind]
    if "h" in names:
        values[names.index("h")] = texture.omega
    if texture.kind == "cloud":
        values.append(1.0 / (1.0 - (1.0 + 2.0 * texture.value("h"))))   # cloud.c's maxval
    return values


def mapping_block(texture: SolidTexture, shape: Shape | None, origin: np.ndarray,
                  uvs: bool = False) -> np.ndarray:
    """The texture's mapping on `shape` (None: a mesh's triangles, with vertex `uvs` or
    not), for points relative to the scene's `origin` (4 x 4)."""
    assert texture.mapping is not None
    block = np.zeros(MAPPING_FLOATS)
    to_model = texture.to_model() @ origin
    block[0] = MAPPINGS.index(texture.mapping.kind)
    block[1] = primitive_kind(shape)
    block[2] = float(uvs) if shape is None else shape.parameter
    block[4:16] = to_model[:3].reshape(-1)
    if texture.mapping.kind == "uv":
        if shape is not None:
            assert shape.placement is not None
            to_shape = np.linalg.inv(shape.placement) @ primitive_point(texture, shape)
            block[16:28] = (to_shape @ origin)[:3].reshape(-1)
            block[28:40] = shape.placement[:3].reshape(-1)
    else:
        block[16:28] = texture.mapping.rows().reshape(-1)
    block[40:52] = primitive_to_world(shape)[:3].reshape(-1)
    forward = np.linalg.inv(texture.own)
    block[52:55], block[56:59] = forward[:3, 0], forward[:3, 1]
    block[60:63] = texture.own[0, [0, 1, 3]]
    block[64:67] = texture.own[1, [0, 1, 3]]
    return block


def noise_words() -> tuple[np.ndarray, np.ndarray]:
    """The noise tables as noise.wgsl reads them, each RTable value as its 16-bit CRC (R =
    crc / 32768 - 1): NOISE_PAIRS' word i holds CRCs i and i + 1 (low half first); NOISE_CORNERS'
    words 2j, 2j + 1 hold CRCs m .. m + 3 for m = hashTable[j] & 0xFF."""
    hashes, randoms = noise_tables()
    crcs = np.round((np.append(randoms, -1.0) + 1.0) * 32768.0).astype(np.uint32)
    pairs = crcs[:-1] | crcs[1:] << 16
    m = hashes & 0xFF
    return pairs, np.stack([pairs[m], pairs[m + 2]], -1).reshape(-1)


def image_block(image: TextureImage) -> np.ndarray:
    """An image's floats: its head, its pixels' packed colours, then its alpha."""
    height, width, channels = image.colours.shape
    colours = image.colours.reshape(-1, channels).astype(np.float64)
    packed = colours[:, 0] if channels == 1 else colours @ [1.0, 256.0, 65536.0]
    alpha = [] if image.alpha is None else [image.alpha.reshape(-1).astype(np.float64)]
    head = [width, height, channels, float(image.alpha is not None)]
    return np.concatenate([head, packed, *alpha])


def texture_data(scene: Scene, geometry) -> np.ndarray:  # type: ignore[no-untyped-def]
    """The whole buffer for the scene drawn from `geometry` (its origin, its draws' faces)."""
    from wgshade.gpu.uniforms import fill_material_row

    hashes, _ = noise_tables()
    starts = texture_starts(scene)
    textures = [(index, texture, place == len(obj.material.textures) - 1)
                for index, obj in enumerate(scene.objects)
                for place, texture in enumerate(obj.material.textures)]
    records = np.zeros((len(textures), RECORD))
    surfaces = np.zeros(sum(texture.surface is not None for _, texture, _ in textures),
                        layout.dtype(layout.MATERIAL))
    colormaps = np.zeros((sum(texture.colormap is not None for _, texture, _ in textures),
                          256, 4))
    surfaces_at = RECORDS + RECORD * len(textures)
    colormaps_at = surfaces_at + MATERIAL_FLOATS * len(surfaces)
    mappings: list[np.ndarray] = []
    mappings_at = colormaps_at + COLORMAP_FLOATS * len(colormaps)
    images: dict[int, tuple[int, np.ndarray]] = {}   # by id: where it begins, its floats
    images_at = mappings_at + MAPPING_FLOATS * sum(texture.mapping is not None
                                                   for _, texture, _ in textures)
    origin = np.eye(4)
    origin[:3, 3] = geometry.origin
    surface_count = colormap_count = 0
    for number, (index, texture, last) in enumerate(textures):
        record = records[number]
        record[0] = TEXTURE_KINDS.index(texture.kind) + 1
        record[1] = float(last)
        record[3] = -1.0
        if texture.surface is not None:
            fill_material_row(surfaces[surface_count], texture.surface, index,
                              geometry.draws[index].first_face, starts[index])
            record[2] = surfaces_at + MATERIAL_FLOATS * surface_count
            surface_count += 1
        if texture.colormap is not None:
            colormaps[colormap_count, :, :3] = texture.colormap
            record[3] = colormaps_at + COLORMAP_FLOATS * colormap_count
            colormap_count += 1
        if texture.image is not None:
            if id(texture.image) not in images:
                block = image_block(texture.image)
                images[id(texture.image)] = (images_at, block)
                images_at += len(block)
            record[3] = images[id(texture.image)][0]
        record[4:16] = (texture.to_texture @ origin)[:3].reshape(-1)
        values = record_values(texture)
        record[16:16 + len(values)] = values
        if texture.mapping is not None:
            record[16 + len(values)] = mappings_at + MAPPING_FLOATS * len(mappings)
            mesh = scene.objects[index].mesh
            mappings.append(mapping_block(texture, mesh.shape, origin, mesh.uvs is not None))
        record[24:36] = (texture.to_ray @ origin)[:3].reshape(-1)
    if images_at > MAX_TEXTURE_FLOATS:
        raise InputError(f"the scene's images and textures take {images_at} floats; at most "
                         f"{MAX_TEXTURE_FLOATS} (16M: about 16M pixels of images) are supported")
    head = np.zeros(RECORDS, np.float32)
    head[:len(hashes)] = hashes
    for name, words in zip(("NOISE_PAIRS", "NOISE_CORNERS"), noise_words()):
        head[layout.TEXTURE_LAYOUT[name]:][:len(words)] = words.view(np.float32)
    data = np.concatenate([head, np.concatenate([
        records.reshape(-1), surfaces.view(np.float32).reshape(-1).astype(np.float64),
        colormaps.reshape(-1), *mappings,
        *(block for _, block in images.values())]).astype(np.float32)])
    assert len(data) == texture_floats(scene)   # (which decides the pipelines' storage reads)
    return data
