"""The fast path for cffi type names gives exactly the types cffi's own parser gives."""

from __future__ import annotations

import cffi.cparser
import pytest

from wgshade import cffi_types
from wgshade.gpu import get_device


@pytest.fixture(scope="module")
def ffi():
    get_device()  # installs the fast path on wgpu-py's ffi
    from wgpu.backends.wgpu_native._ffi import ffi
    return ffi


def slow_parse(ffi, cdecl: str):
    """cffi's own answer: the class's method, which the instance attribute bypasses."""
    return cffi.cparser.Parser.parse_type_and_quals(ffi._parser, cdecl)


def test_the_fast_path_is_installed(ffi) -> None:
    assert getattr(ffi._parser.parse_type_and_quals, "wgshade_fast_path", False)
    assert cffi_types.install(ffi)  # a second install keeps the one fast path


def test_typedef_names_pointers_and_arrays_match_cffi(ffi) -> None:
    names = sorted(key.split(" ", 1)[1] for key in ffi._parser._declarations
                   if key.startswith("typedef WGPU"))
    assert len(names) > 100
    sample = names[::20] + ["WGPURenderPipelineDescriptor", "WGPUBindGroupEntry",
                            "WGPUChainedStruct", "WGPUFeatureName"]
    fast = ffi._parser.parse_type_and_quals
    for name in sample:
        for cdecl in (name, f"{name} *", f"{name}[]", f"{name} []", f" {name} * "):
            assert fast(cdecl) == slow_parse(ffi, cdecl), cdecl


def test_primitive_names_match_cffi(ffi) -> None:
    fast = ffi._parser.parse_type_and_quals
    for cdecl in ("uint8_t *", "uint32_t []", "char[]", "uintptr_t", "float", "int64_t *"):
        assert fast(cdecl) == slow_parse(ffi, cdecl), cdecl


def test_qualifiers_and_callback_signatures_match_cffi(ffi) -> None:
    fast = ffi._parser.parse_type_and_quals
    for cdecl in ("WGPUDevice const *", "WGPUColor const", "void *",
                  "void(WGPUMapAsyncStatus, WGPUStringView, void *, void *)",
                  "void(WGPUDevice const *, WGPUErrorType, WGPUStringView, void *, void *)",
                  "void(WGPULogLevel, WGPUStringView, void *)"):
        assert fast(cdecl) == slow_parse(ffi, cdecl), cdecl


def test_everything_else_goes_to_cffi(ffi) -> None:
    fast = ffi._parser.parse_type_and_quals
    for cdecl in ("WGPUColor[4]", "int(WGPUColor)", "void(void)", "void", "const WGPUColor *",
                  "void(WGPUColor[], int *)"):
        assert fast(cdecl) == slow_parse(ffi, cdecl), cdecl
    with pytest.raises(cffi.CDefError):
        fast("no_such_type_t *")


def test_new_structs_work_through_the_fast_path(ffi) -> None:
    colour = ffi.new("WGPUColor *")
    colour.r = 0.25
    assert colour.r == 0.25
    assert ffi.typeof("WGPUColor *").item is ffi.typeof("WGPUColor")
    assert len(ffi.new("WGPUColor[]", 3)) == 3


DECLARATIONS_DIGEST = """
import hashlib
from wgshade.gpu import get_device
get_device()
from wgpu.backends.wgpu_native._ffi import ffi
declared = sorted((name, str(kind), quals) for name, (kind, quals)
                  in ffi._parser._declarations.items())
print(hashlib.sha256(repr(declared).encode()).hexdigest())
"""


def test_parsed_headers_come_back_from_the_cache_as_parsed(tmp_path) -> None:
    """wgpu.h's syntax tree is kept on disk: a second start reads it (or, where the file is
    broken, parses again), and cffi's declarations are the same either way."""
    import os
    import subprocess
    import sys

    environment = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}

    def declarations_digest() -> str:
        return subprocess.run([sys.executable, "-c", DECLARATIONS_DIGEST], env=environment,
                              capture_output=True, text=True, check=True).stdout.strip()

    parsed = declarations_digest()
    kept = sorted((tmp_path / "wgshade").glob("cdef-*.pickle"))
    assert kept and max(path.stat().st_size for path in kept) > 100_000   # wgpu.h's tree
    written = [path.stat().st_mtime_ns for path in kept]
    assert declarations_digest() == parsed
    assert [path.stat().st_mtime_ns for path in kept] == written   # read, not parsed again
    for path in kept:
        path.write_bytes(b"not a pickle")
    assert declarations_digest() == parsed
    assert all(path.read_bytes() != b"not a pickle" for path in kept)   # written again
