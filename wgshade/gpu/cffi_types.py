"""A fast path for the C type names that wgpu-py hands to cffi, to cut the cold start.

wgpu-py's native backend calls `ffi.new("WGPUSomething *")` with about 70 different type
strings on the way to a first picture. cffi parses each new string with pycparser inside a
preamble that redeclares every typedef of wgpu.h, about 30 ms a string on this machine: 2.3 s
of a 3.5 s `wgshade render`. Nearly all of them are a declared typedef name, a pointer to one,
or an array of one, and the rest are callback signatures made of such names; the already
parsed declarations answer these directly, giving the very same type objects. Anything else
goes to cffi's parser as before.

This relies on cffi's parser internals (`FFI._parser`, `Parser._declarations`,
`Parser._get_type_pointer`, `cffi.model`); where they are missing the fast path is simply not
installed, and wgpu-py works as it always did, only slower to start.

Before that, wgpu-py's import hands all of wgpu.h to `ffi.cdef`, and pycparser's parse of it
took 0.1-0.3 s of every start. `cache_parsed_headers` keeps pycparser's syntax tree of each
text it parses, in the user's cache folder, keyed by the text and the versions of Python,
pycparser and cffi: later starts load the tree (20-30 ms) and cffi reads it as before.
A fresh parser's first text (wgpu.h's `ffi.cdef`) keeps what cffi made of it instead, its
declarations (`Parser._declarations` and the rest of the parser's state), which load in
3 ms where the tree took 58 ms to load and cffi 45 ms more to read.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import re
import sys
import tempfile
from typing import Any

_SIMPLE_TYPE = re.compile(r"\s*(\w+)(\s+const)?\s*(\*|\[\s*\])?\s*")
_CALLBACK_TYPE = re.compile(r"\s*void\s*\(([\w\s,*]*)\)\s*")


def install(ffi: Any) -> bool:
    """Give `ffi` the fast path; False where this cffi does not look as expected."""
    try:
        from cffi import model

        parser = ffi._parser
        declarations = parser._declarations
        parse_slowly = parser.parse_type_and_quals
        pointer_to = parser._get_type_pointer
        as_argument = parser._as_func_arg
        primitives = model.PrimitiveType.ALL_PRIMITIVE_TYPES
        void, const = model.void_type, model.Q_CONST
    except (ImportError, AttributeError):
        return False
    if getattr(parse_slowly, "wgshade_fast_path", False):
        return True

    def simple_type(cdecl: str) -> tuple[Any, int] | None:
        """NAME, NAME const, NAME *, NAME const *, NAME[] for a declared or primitive NAME."""
        match = _SIMPLE_TYPE.fullmatch(cdecl)
        if match is None:
            return None
        name, is_const, suffix = match.groups()
        declared = declarations.get("typedef " + name)
        if declared is not None:
            base, quals = declared
        elif name in primitives:
            base, quals = model.PrimitiveType(name), 0
        elif name == "void" and suffix == "*":
            base, quals = void, 0
        else:
            return None
        if is_const:
            quals |= const
        if suffix == "*":
            return pointer_to(base, quals), 0
        if suffix:
            return model.ArrayType(base, None), quals
        return base, quals

    def callback_type(cdecl: str) -> tuple[Any, int] | None:
        """void(ARGUMENT, ...), each argument a simple type: wgpu-py's callback signatures."""
        match = _CALLBACK_TYPE.fullmatch(cdecl)
        if match is None or not match.group(1).strip():
            return None
        arguments = [simple_type(text) for text in match.group(1).split(",")]
        if any(argument is None for argument in arguments):
            return None
        return model.RawFunctionType(tuple(as_argument(*argument) for argument in arguments),
                                     void, False, None), 0

    def parse_type_and_quals(cdecl: str) -> tuple[Any, int]:
        parsed = simple_type(cdecl) or callback_type(cdecl)
        return parsed if parsed is not None else parse_slowly(cdecl)

    parse_type_and_quals.wgshade_fast_path = True  # type: ignore[attr-defined]
    parser.parse_type_and_quals = parse_type_and_quals
    return True


# Only texts this long are kept (wgpu.h, and the preamble of its typedefs with which cffi
# parses each type name it does not know, are 80-110 thousand characters), and at most this
# many trees, the least recently used dropped first: the patch is the process's, and the type
# names vary with what a program draws (about 150 over the test suite).
SHORTEST_KEPT_TEXT = 16_000
MOST_KEPT_TREES = 64


def cache_folder() -> str:
    """Where parsed headers are kept: $XDG_CACHE_HOME/wgshade, else ~/.cache/wgshade."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "wgshade")


def _kept_path(kind: str, versions: str, text: str) -> str:
    digest = hashlib.sha256((versions + text).encode()).hexdigest()[:40]
    return os.path.join(cache_folder(), f"{kind}-{digest}.pickle")


def _read_kept(path: str) -> Any:
    """What _keep left at `path`; raises where there is none, or it is unreadable."""
    with open(path, "rb") as stream:
        value = pickle.load(stream)
    os.utime(path)   # (used: the last to be dropped)
    return value


def _keep(path: str, value: Any) -> None:
    """`value` pickled at `path`, whole or not at all; nothing where the home is read-only."""
    try:
        os.makedirs(cache_folder(), mode=0o700, exist_ok=True)
        _drop_least_recently_used(cache_folder(), MOST_KEPT_TREES - 1)
        handle, temporary = tempfile.mkstemp(dir=cache_folder(), suffix=".partial")
        with os.fdopen(handle, "wb") as stream:
            pickle.dump(value, stream, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(temporary, path)
    except Exception:   # parsed again next time
        pass


class _CachingParser:
    """pycparser's parser, its trees kept on disk by the text parsed (see the module's note)."""

    def __init__(self, parser: Any, versions: str) -> None:
        self._parser = parser
        self._versions = versions

    def parse(self, text: str) -> Any:
        if len(text) < SHORTEST_KEPT_TEXT:
            return self._parser.parse(text)
        path = _kept_path("cdef", self._versions, text)
        try:
            return _read_kept(path)
        except Exception:   # none yet, or unreadable: parse, and keep it for next time
            pass
        tree = self._parser.parse(text)
        _keep(path, tree)
        return tree

    def __getattr__(self, name: str) -> Any:
        return getattr(self._parser, name)


# What a cffi Parser's parse leaves behind, and is kept of a fresh parser's first text.
PARSER_STATE = ("_declarations", "_int_constants", "_included_declarations",
                "_anonymous_counter", "_recomplete", "_uses_new_feature")


def _caching_declarations(parse: Any, versions: str) -> Any:
    """cffi's Parser.parse, where the parser is fresh (nothing declared yet) and the text long,
    keeping the parser's state afterwards on disk by the text and options, and loading it in
    place of parsing next time."""

    def caching_parse(parser: Any, csource: str, override: bool = False,
                      packed: bool = False, pack: int | None = None,
                      dllexport: bool = False) -> None:
        fresh = not (parser._declarations or parser._int_constants
                     or parser._included_declarations or parser._anonymous_counter)
        if not fresh or len(csource) < SHORTEST_KEPT_TEXT:
            return parse(parser, csource, override, packed, pack, dllexport)
        path = _kept_path("declarations", versions,
                          f"{override} {packed} {pack} {dllexport}\n{csource}")
        try:
            state = _read_kept(path)
            if isinstance(state, dict) and set(state) == set(PARSER_STATE):
                for name, value in state.items():
                    setattr(parser, name, value)
                return None
        except Exception:   # none yet, or unreadable: parse, and keep it for next time
            pass
        parse(parser, csource, override, packed, pack, dllexport)
        # (one pickle: the types the declarations share stay shared)
        _keep(path, {name: getattr(parser, name) for name in PARSER_STATE})
        return None

    caching_parse.wgshade_cache = True  # type: ignore[attr-defined]
    return caching_parse


def _drop_least_recently_used(folder: str, kept: int) -> None:
    """Remove the folder's trees and declarations but the `kept` most recently used."""
    trees = [entry for entry in os.scandir(folder)
             if entry.name.startswith(("cdef-", "declarations-"))
             and entry.name.endswith(".pickle")]
    trees.sort(key=lambda entry: entry.stat().st_mtime_ns, reverse=True)
    for entry in trees[kept:]:
        try:
            os.unlink(entry.path)
        except OSError:   # (another process dropped it first)
            pass


def cache_parsed_headers() -> bool:
    """Make cffi's parses of C text go through _CachingParser, and a fresh parser's first
    through _caching_declarations (once); False where this cffi does not look as expected."""
    try:
        import cffi
        import cffi.cparser as cparser
        import pycparser

        make_parser = cparser._get_parser
        parse = cparser.Parser.parse
        fresh = cparser.Parser()
        if not all(hasattr(fresh, name) for name in PARSER_STATE):
            return False
    except (ImportError, AttributeError):
        return False
    if getattr(make_parser, "wgshade_cache", False):
        return True
    versions = f"{sys.version} pycparser {pycparser.__version__} cffi {cffi.__version__}\n"

    def caching_parser() -> _CachingParser:
        return _CachingParser(make_parser(), versions)

    caching_parser.wgshade_cache = True  # type: ignore[attr-defined]
    cparser._get_parser = caching_parser
    if not getattr(parse, "wgshade_cache", False):
        cparser.Parser.parse = _caching_declarations(parse, versions)
    return True
