"""Writing pictures: checked before any work is done, written atomically."""

from __future__ import annotations

import os
import sys
import tempfile

import numpy as np

from wgshade.scene import InputError

IMAGE_EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")


STANDARD_OUTPUT = "-"  # `-o -`: the picture as PNG on standard output


def check_output_path(path: str, extensions: tuple[str, ...] = IMAGE_EXTENSIONS) -> None:
    """Refuse an output path that cannot be written, before anything is rendered."""
    if path == STANDARD_OUTPUT and ".png" in extensions:
        return
    extension = os.path.splitext(path)[1].lower()
    if extension not in extensions:
        raise InputError(f"{path}: unsupported output format {extension or '(none)'!r}; "
                         f"use one of {', '.join(extensions)}")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise InputError(f"{path}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK):
        raise InputError(f"{path}: folder {folder} is not writable")
    if os.path.isdir(path):
        raise InputError(f"{path}: is a folder")


def write_bytes_atomically(path: str, data: bytes) -> None:
    """Write to a temporary file beside `path`, then rename: never a partial file."""
    folder = os.path.dirname(os.path.abspath(path))
    handle, temporary = tempfile.mkstemp(prefix=".wgshade-", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, 0o644)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def encode_image(image: np.ndarray, extension: str) -> bytes:
    import imageio.v3 as iio

    if extension.lower() in (".jpg", ".jpeg"):
        image = image[..., :3]
    # Pillow for every format: imageio's default for TIFF (its legacy plugin) calls numpy's
    # removed tostring() under numpy 2.
    return iio.imwrite("<bytes>", image, extension=extension.lower(), plugin="pillow")


def write_image(path: str, image: np.ndarray) -> None:
    check_output_path(path)
    if path == STANDARD_OUTPUT:
        sys.stdout.buffer.write(encode_image(image, ".png"))
        sys.stdout.buffer.flush()
        return
    write_bytes_atomically(path, encode_image(image, os.path.splitext(path)[1]))
