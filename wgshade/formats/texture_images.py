"""Image textures' files: Rayshade's own formats (image.c: its generic raw format, a `W H`
line then each pixel's R G B bytes, row by row from v = 0; and the Utah Raster Toolkit's RLE,
read here by a small reader of its own) and whatever imageio reads (PNG, JPEG, TIFF, ...),
whose top row is the image's top, v = 1. Each becomes a TextureImage, row 0 at v = 0."""

from __future__ import annotations

import re
import struct

import numpy as np

from wgshade.scene.errors import InputError
from wgshade.scene.textures import TextureImage

RAW_HEADER = re.compile(rb"\s*(\d+)\s+(\d+)")
RLE_MAGIC = b"\x52\xcc"


def read_texture_image(path: str, name: str) -> TextureImage:
    """The image in file `path` (`name`: as the scene wrote it, for errors)."""
    try:
        with open(path, "rb") as stream:
            data = stream.read()
    except OSError as error:
        raise InputError(f"cannot read image {name!r} ({error.strerror})") from None
    if data.startswith(RLE_MAGIC):
        return rle_image(data, name)
    first_line = data[:data.find(b"\n") + 1] if b"\n" in data[:100] else b""
    if (header := RAW_HEADER.match(first_line)) is not None:
        return raw_image(data[len(first_line):], int(header[1]), int(header[2]), name)
    return imageio_image(path, name)


def raw_image(pixels: bytes, width: int, height: int, name: str) -> TextureImage:
    """Rayshade's generic format (image.c): 3 channels, no alpha."""
    if width * height == 0:
        raise InputError(f"image {name!r} has no pixels ({width} x {height})")
    if len(pixels) < 3 * width * height:
        raise InputError(f"image {name!r}: {width} x {height} pixels need {3 * width * height} "
                         f"bytes after its header, it has {len(pixels)}")
    colours = np.frombuffer(pixels, np.uint8, 3 * width * height).reshape(height, width, 3)
    return TextureImage(colours.copy(), None, name)


def imageio_image(path: str, name: str) -> TextureImage:
    """A picture imageio reads, turned so that row 0 is its bottom; 16-bit and float pictures
    taken to bytes, grey with or without alpha as 1 channel."""
    import imageio.v3 as iio

    try:
        array = np.asarray(iio.imread(path))
    except Exception as error:   # (imageio's plugins raise what they raise)
        raise InputError(f"cannot read image {name!r} ({str(error).splitlines()[0]})") from None
    if array.ndim == 2:
        array = array[..., None]
    if array.ndim != 3 or array.shape[2] not in (1, 2, 3, 4):
        raise InputError(f"image {name!r}: unsupported shape {array.shape} (one picture of "
                         f"1 to 4 channels)")
    return split_alpha(to_bytes(array, name)[::-1], name)


def to_bytes(array: np.ndarray, name: str) -> np.ndarray:
    if array.dtype == np.uint8:
        return array
    if array.dtype == np.uint16:
        return np.round(array / 257.0).astype(np.uint8)
    if np.issubdtype(array.dtype, np.floating):
        return np.round(np.clip(np.nan_to_num(array), 0.0, 1.0) * 255.0).astype(np.uint8)
    if array.dtype == np.bool_:
        return array.astype(np.uint8) * 255
    raise InputError(f"image {name!r}: unsupported pixel type {array.dtype}")


def split_alpha(array: np.ndarray, name: str) -> TextureImage:
    """H x W x C bytes, alpha last where C is 2 or 4."""
    if array.shape[2] in (2, 4):
        return TextureImage(np.ascontiguousarray(array[..., :-1]),
                            np.ascontiguousarray(array[..., -1]), name)
    return TextureImage(np.ascontiguousarray(array), None, name)


# The Utah RLE format (rle.h, Runsv.c): a header, then opcodes each a byte and a byte of
# operand (LONG: the operand a 16-bit word after them instead).
RLE_ALPHA, RLE_NO_BACKGROUND, RLE_COMMENT = 0x4, 0x2, 0x8
SKIP_LINES, SET_COLOUR, SKIP_PIXELS, BYTE_DATA, RUN_DATA, END = 1, 2, 3, 5, 6, 7
LONG = 0x40


def rle_image(data: bytes, name: str) -> TextureImage:
    """A Utah RLE file's first picture: its scanlines from ymin up (row 0 at v = 0, as
    Rayshade's URT reader keeps them), alpha where it has one, 1 or 3 colours."""
    try:
        return _rle_image(data, name)
    except (struct.error, IndexError):
        raise InputError(f"cannot read image {name!r} (a truncated RLE file)") from None


def _rle_image(data: bytes, name: str) -> TextureImage:
    xpos, ypos, width, height, flags, colours, bits, maps, map_length = struct.unpack_from(
        "<4H5B", data, 2)
    if bits != 8 or colours not in (1, 3) or width * height == 0:
        raise InputError(f"image {name!r}: RLE of {colours} colours of {bits} bits, "
                         f"{width} x {height}: expected 1 or 3 colours of 8 bits")
    at = 15
    if flags & RLE_NO_BACKGROUND:
        at += 1
    else:
        at += colours + (1 - colours % 2)   # (the background, padded to an even length)
    at += 2 * maps * (1 << map_length) if maps else 0
    if flags & RLE_COMMENT:
        (length,) = struct.unpack_from("<H", data, at)
        at += 2 + length + length % 2
    planes = np.zeros((colours + 1, height, width), np.uint8)   # alpha last
    alpha = bool(flags & RLE_ALPHA)
    channel, row, column = 0, 0, 0
    while at + 1 < len(data):
        code, operand = data[at], data[at + 1]
        at += 2
        if code & LONG:
            (operand,) = struct.unpack_from("<H", data, at)
            at += 2
        code &= ~LONG
        if code == SKIP_LINES:
            row, column = row + operand, 0
        elif code == SET_COLOUR:
            channel, column = (colours if operand == 255 else operand), 0
        elif code == SKIP_PIXELS:
            column += operand
        elif code in (BYTE_DATA, RUN_DATA):
            count = operand + 1
            if code == BYTE_DATA:
                values = np.frombuffer(data, np.uint8, count, at)
                at += count + count % 2
            else:
                values = np.full(count, data[at], np.uint8)
                at += 2
            if row < height and channel <= colours:
                span = max(0, min(count, width - column))
                planes[channel, row, column:column + span] = values[:span]
            column += count
        elif code == END:
            break
        else:
            raise InputError(f"image {name!r}: unknown RLE opcode {code}")
    del xpos, ypos
    return TextureImage(np.ascontiguousarray(np.moveaxis(planes[:colours], 0, -1)),
                        planes[colours].copy() if alpha else None, name)
