"""The fast path for cffi type names gives exactly the types cffi's own parser gives."""

from __future__ import annotations

import cffi.cparser
import pytest

from wgshade.gpu import cffi_types
from wgshade.gpu.device import get_device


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
from wgshade.gpu.device import get_device
get_device()
from wgpu.backends.wgpu_native._ffi import ffi
declared = sorted((name, str(kind), quals) for name, (kind, quals)
                  in ffi._parser._declarations.items())
constants = sorted(ffi._parser._int_constants.items())
colour = ffi.new("WGPUColor *")
colour.g = 0.5
assert colour.g == 0.5 and ffi.sizeof("WGPUColor") == 32
print(hashlib.sha256(repr((declared, constants)).encode()).hexdigest())
"""


def test_parsed_headers_come_back_from_the_cache_as_parsed(tmp_path) -> None:
    """wgpu.h's declarations (what cffi made of its `cdef`) and the syntax trees of the other
    long texts cffi parses are kept on disk: a second start reads them (or, where a file is
    broken, parses again), and cffi's declarations and constants are the same either way."""
    import os
    import subprocess
    import sys

    environment = {**os.environ, "XDG_CACHE_HOME": str(tmp_path)}

    def declarations_digest() -> str:
        return subprocess.run([sys.executable, "-c", DECLARATIONS_DIGEST], env=environment,
                              capture_output=True, text=True, check=True).stdout.strip()

    parsed = declarations_digest()
    declarations = sorted((tmp_path / "wgshade").glob("declarations-*.pickle"))
    assert len(declarations) == 1 and declarations[0].stat().st_size > 50_000   # wgpu.h's
    kept = sorted((tmp_path / "wgshade").glob("*.pickle"))
    assert len(kept) > 1
    written = [path.stat().st_ino for path in kept]
    assert declarations_digest() == parsed
    assert [path.stat().st_ino for path in kept] == written   # read, not written again
    for path in kept:
        path.write_bytes(b"not a pickle")
    assert declarations_digest() == parsed
    assert all(path.read_bytes() != b"not a pickle" for path in kept)   # written again


def test_the_cache_keeps_the_most_recently_used_trees(tmp_path, monkeypatch) -> None:
    """At most MOST_KEPT_TREES trees: a new one drops the least recently used, and a tree
    read back counts as used; texts too short to be worth keeping are parsed, not kept."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(cffi_types, "MOST_KEPT_TREES", 3)

    class Counting:
        parses = 0

        def parse(self, text: str) -> str:
            Counting.parses += 1
            return text.upper()

    parser = cffi_types._CachingParser(Counting(), "versions\n")
    long_text = "x" * cffi_types.SHORTEST_KEPT_TEXT
    texts = [f"{long_text} {k}" for k in range(5)]
    folder = tmp_path / "wgshade"

    def kept() -> set:
        return set(folder.glob("cdef-*.pickle"))

    import os
    import time
    files = {}
    for age, text in zip((300, 200, 100), texts[:3]):   # written long ago, oldest first
        before = kept()
        assert parser.parse(text) == text.upper()
        (files[text],) = kept() - before
        os.utime(files[text], (time.time() - age, time.time() - age))
    assert len(kept()) == 3 and Counting.parses == 3
    assert parser.parse(texts[0]) == texts[0].upper() and Counting.parses == 3   # read back
    parser.parse(texts[3])   # drops the least recently used: texts[1]
    assert len(kept()) == 3 and files[texts[1]] not in kept()
    assert files[texts[0]] in kept() and files[texts[2]] in kept()
    assert Counting.parses == 4
    parser.parse("short")   # parsed, not kept
    assert Counting.parses == 5 and len(kept()) == 3
