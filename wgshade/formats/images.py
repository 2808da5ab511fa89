"""Writing pictures: checked before any work is done, written atomically."""

from __future__ import annotations

import os
import sys
import tempfile

import numpy as np

from wgshade.scene.errors import InputError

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


def check_distinct_paths(paths: dict[str, str]) -> None:
    """Refuse, before anything is rendered, two outputs (flag: path) that name one file,
    however spelt: the second would silently replace the first."""
    seen: dict[str, str] = {}
    for flag, path in paths.items():
        if path == STANDARD_OUTPUT:
            continue
        key = os.path.normcase(os.path.realpath(path))
        if key in seen:
            raise InputError(f"{path}: {seen[key]} and {flag} both write this file; give "
                             "each output its own")
        seen[key] = flag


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
    if extension.lower() == ".png":
        return encode_fast_png(image)
    import imageio.v3 as iio

    if extension.lower() in (".jpg", ".jpeg"):
        image = image[..., :3]
    # Pillow for every format: imageio's default for TIFF (its legacy plugin) calls numpy's
    # removed tostring() under numpy 2.
    return iio.imwrite("<bytes>", image, extension=extension.lower(), plugin="pillow")


# zlib's fastest level with run-length matching: a 512x512 picture encodes in 8 ms against
# Pillow's default 26 ms (level 6), for files about as small (rendered pictures are runs of
# flat background and smooth shading). Every PNG wgshade writes uses it.
FAST_PNG = {"compress_level": 1, "compress_type": 3}   # zlib's Z_RLE


def encode_fast_png(image: np.ndarray, text: dict[str, str] | None = None) -> bytes:
    """A PNG of the picture, quickly (FAST_PNG), with optional text chunks."""
    import io

    from PIL import Image, PngImagePlugin

    info = PngImagePlugin.PngInfo()
    for key, value in (text or {}).items():
        info.add_text(key, value)
    stream = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(stream, format="png", pnginfo=info,
                                                     **FAST_PNG)
    return stream.getvalue()


def write_image(path: str, image: np.ndarray) -> None:
    check_output_path(path)
    if path == STANDARD_OUTPUT:
        sys.stdout.buffer.write(encode_image(image, ".png"))
        sys.stdout.buffer.flush()
        return
    write_bytes_atomically(path, encode_image(image, os.path.splitext(path)[1]))


# Files for the outputs beyond colour, by what they hold: the formats each may be written in.
ARRAY_EXTENSIONS: dict[str, tuple[str, ...]] = {
    "depth": (".npy", ".exr", ".png"),
    "normal": (".npy", ".exr", ".png"),
    "ids": (".npy", ".png"),
    "position": (".npy", ".exr"),
}
# A 16-bit depth PNG's levels per scene unit unless told: millimetres where the unit is the
# metre, the convention of Kinect-style depth images.
DEFAULT_DEPTH_SCALE = 1000.0
DEPTH_SCALE_KEY = "wgshade:depth-scale"   # the PNG text chunk that states the scale


def check_array_path(path: str, what: str) -> None:
    """Refuse, before anything is rendered, a path that this kind of array cannot go to."""
    check_output_path(path, ARRAY_EXTENSIONS[what])
    if path.lower().endswith(".exr"):
        _encode_exr(np.zeros((1, 1), np.float32), path)


def _encode_exr(values: np.ndarray, path: str) -> bytes:
    import warnings

    import imageio.v3 as iio

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # imageio's own, before it finds no plugin
            return iio.imwrite("<bytes>", values.astype(np.float32), extension=".exr")
    except Exception:
        raise InputError(f"{path}: no imageio plugin here writes EXR (install "
                         "opencv-python-headless or the FreeImage library), or use .npy"
                         ) from None


def _encode_npy(values: np.ndarray) -> bytes:
    import io

    stream = io.BytesIO()
    np.save(stream, np.ascontiguousarray(values), allow_pickle=False)
    return stream.getvalue()


def encode_depth(depth: np.ndarray, path: str, scale: float = DEFAULT_DEPTH_SCALE) -> bytes:
    """A depth map as .npy or .exr (float32, +inf where nothing is drawn), or as a 16-bit
    grey PNG of round(depth x scale) with 0 where nothing is drawn, the scale stated in the
    file's text chunk DEPTH_SCALE_KEY."""
    extension = os.path.splitext(path)[1].lower()
    if extension == ".npy":
        return _encode_npy(depth)
    if extension == ".exr":
        return _encode_exr(depth, path)
    import imageio.v3 as iio
    from PIL import PngImagePlugin

    drawn = np.isfinite(depth)
    levels = np.where(drawn, np.round(depth.astype(np.float64) * scale), 0.0)
    if drawn.any() and (levels[drawn].min() < 1 or levels[drawn].max() > 65535):
        raise InputError(f"{path}: depths {float(depth[drawn].min()):g} to "
                         f"{float(depth[drawn].max()):g} do not fit a 16-bit PNG at "
                         f"--depth-scale {scale:g} (levels 1 to 65535); give another scale, "
                         "or write .npy")
    info = PngImagePlugin.PngInfo()
    info.add_text(DEPTH_SCALE_KEY, repr(float(scale)))
    return iio.imwrite("<bytes>", levels.astype(np.uint16), extension=".png", plugin="pillow",
                       pnginfo=info)


def encode_normals(normals: np.ndarray, path: str) -> bytes:
    """Unit normals as .npy or .exr (float32), or as an 8-bit PNG picture of (n + 1) / 2
    (black where nothing is drawn)."""
    extension = os.path.splitext(path)[1].lower()
    if extension == ".npy":
        return _encode_npy(normals)
    if extension == ".exr":
        return _encode_exr(normals, path)
    drawn = np.any(normals != 0.0, axis=-1, keepdims=True)
    picture = np.where(drawn, np.round((normals + 1.0) * 127.5), 0.0).astype(np.uint8)
    return encode_image(picture, ".png")


def encode_ids(objects: np.ndarray, faces: np.ndarray, path: str) -> bytes:
    """Object and face indices as .npy ((H, W, 2) int32: object, face; -1 where nothing is
    drawn), or the objects alone as a 16-bit grey PNG of object index + 1 (0: nothing)."""
    if path.lower().endswith(".npy"):
        return _encode_npy(np.stack([objects, faces], axis=-1).astype(np.int32))
    if objects.max(initial=-1) + 1 > 65535:
        raise InputError(f"{path}: more than 65534 objects do not fit a 16-bit PNG; write .npy")
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", (objects + 1).astype(np.uint16), extension=".png",
                       plugin="pillow")


def encode_positions(positions: np.ndarray, path: str) -> bytes:
    """World points as .npy (float64) or .exr (float32), NaN where nothing is drawn."""
    if path.lower().endswith(".npy"):
        return _encode_npy(positions)
    return _encode_exr(positions, path)
