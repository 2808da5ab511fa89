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
"""

from __future__ import annotations

import re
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
