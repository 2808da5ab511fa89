"""WGSL composed from the modules in wgsl/PART/NAME.wgsl.

Each module says what it needs in directive lines (comments to WGSL):
    //! import common, illumination      modules (or interfaces) it uses
    //! provides rays                    interfaces it implements
An interface is a module of directives alone, the one place where modules that stand in for
each other state what they share:
    //! interface rays, default untraced
    //! fn reflected(point: vec3f, normal: vec3f, local: vec3f) -> vec3f
    //! struct Seen
    //! var frame
An import of an interface takes the module asked for that provides it, else its default; that
module must declare each function with the interface's parameter and result types, each struct
and each variable. A pipeline asks for its entry modules (and the providers it chooses); the
composer adds what they import, each module once. Placeholders {{KEY}} are substituted (the
bindings' numbers among them, {{GROUP.NAME}}: gpu/bindings.py); one left over is an error.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from wgshade.gpu import layout
from wgshade.gpu.bindings import wgsl_numbers
from wgshade.model.illumination import POWER_TABLE_SIZE
from wgshade.resources import packaged_folder
from wgshade.scene.textures import TEXTURE_KINDS
from wgshade.trace.offsets import RAY_OFFSET_SHARE

_DIRECTIVE = re.compile(r"^//!\s*(\w+)\s*(.*?)\s*$", re.M)
_PLACEHOLDER = re.compile(r"\{\{([\w.]+)\}\}")
_COMMENT = re.compile(r"//.*")


class ShaderError(RuntimeError):
    """A shader composed wrongly: an unknown module, an interface not met, a placeholder left."""


@dataclass(frozen=True)
class WgslModule:
    name: str
    path: Path
    text: str
    imports: tuple[str, ...]
    provides: tuple[str, ...]
    # an interface's: its default provider ("" none), and what a provider declares
    interface: bool = False
    default: str = ""
    functions: tuple[str, ...] = ()
    structs: tuple[str, ...] = ()
    variables: tuple[str, ...] = ()


@cache
def _module_paths() -> dict[str, Path]:
    """Each module's file by its name (names are unique across the parts)."""
    return {path.stem: path for path in sorted(packaged_folder("wgsl").glob("*/*.wgsl"))}


def module_names() -> list[str]:
    return list(_module_paths())


@cache
def wgsl_module(name: str) -> WgslModule:
    path = _module_paths().get(name)
    if path is None:
        raise ShaderError(f"no WGSL module '{name}' in wgsl/*/")
    text = path.read_text()
    fields: dict[str, list[str]] = {}
    for word, rest in _DIRECTIVE.findall(text):
        fields.setdefault(word, []).append(rest)

    def names(word: str) -> tuple[str, ...]:
        return tuple(item.strip() for line in fields.get(word, []) for item in line.split(",")
                     if item.strip())

    interface, default = False, ""
    if "interface" in fields:
        interface = True
        parts = [part.strip() for part in fields["interface"][0].split(",")]
        if parts[0] != name:
            raise ShaderError(f"{path}: the interface is named '{parts[0]}', its file '{name}'")
        for part in parts[1:]:
            if part.startswith("default "):
                default = part.removeprefix("default ").strip()
    return WgslModule(name, path, text, names("import"), names("provides"), interface, default,
                      tuple(fields.get("fn", [])), names("struct"), names("var"))


def _types(parameters: str) -> list[str]:
    """The types of a parameter list, without the names: "a: vec3f, b: f32" -> vec3f, f32."""
    types, depth, current = [], 0, ""
    for char in parameters + ",":
        if char in "<(":
            depth += 1
        elif char in ">)":
            depth -= 1
        if char == "," and depth == 0:
            if current.strip():
                types.append(re.sub(r"\s+", "", current.split(":", 1)[-1]))
            current = ""
        else:
            current += char
    return types


def _signatures(code: str) -> dict[str, tuple[list[str], str]]:
    """Each `fn NAME(PARAMETERS) -> RESULT` of `code` (comments removed): NAME's parameter
    types and result type ("" for none)."""
    found = {}
    for match in re.finditer(r"\bfn\s+(\w+)\s*\(", code):
        depth, end = 1, match.end()
        while depth and end < len(code):
            depth += {"(": 1, ")": -1}.get(code[end], 0)
            end += 1
        result = re.match(r"\s*(?:->\s*([^{\n]+?))?\s*(?:\{|$)", code[end:])
        found[match.group(1)] = (_types(code[match.end():end - 1]),
                                 re.sub(r"\s+", "", result.group(1) or "") if result else "")
    return found


def check_provider(interface: WgslModule, provider: WgslModule) -> None:
    """That `provider` declares what `interface` asks, as it asks it."""
    if interface.name not in provider.provides:
        raise ShaderError(f"{provider.path.name} is taken for the interface '{interface.name}' "
                          "but does not say it provides it")
    code = _COMMENT.sub("", provider.text)
    functions = _signatures(code)
    for declaration in interface.functions:
        wanted = _signatures("fn " + declaration)
        if len(wanted) != 1:
            raise ShaderError(f"{interface.path.name}: cannot read 'fn {declaration}'")
        (name, signature), = wanted.items()
        found = functions.get(name)
        if found != signature:
            raise ShaderError(f"{provider.path.name} does not provide {interface.name}'s "
                              f"fn {declaration}" + ("" if found is None else
                                                     f" (its types are {found})"))
    for struct in interface.structs:
        if not re.search(rf"\bstruct\s+{struct}\b", code):
            raise ShaderError(f"{provider.path.name} does not provide {interface.name}'s "
                              f"struct {struct}")
    for variable in interface.variables:
        if not re.search(rf"\bvar(?:<[^>]*>)?\s+{variable}\b", code):
            raise ShaderError(f"{provider.path.name} does not provide {interface.name}'s "
                              f"var {variable}")


def composed_modules(requested: Sequence[str], choices: Mapping[str, str] | None = None
                     ) -> list[WgslModule]:
    """The modules asked for and all they import, each once, dependencies first (WGSL does
    not care about order; a reader of the composed text does). `choices` names the provider
    of an interface, where it is imported."""
    asked = [wgsl_module(name) for name in requested]
    providers: dict[str, str] = dict(choices or {})
    for module in asked:
        for interface in module.provides:
            if providers.setdefault(interface, module.name) != module.name:
                raise ShaderError(f"both {providers[interface]} and {module.name} are asked "
                                  f"for, and both provide {interface}")
    order: list[WgslModule] = []
    seen: set[str] = set()

    def visit(name: str) -> None:
        module = wgsl_module(name)
        if module.interface:
            chosen = providers.get(name, module.default)
            if not chosen:
                raise ShaderError(f"the interface '{name}' has no default: ask for one of its "
                                  "providers")
            provider = wgsl_module(chosen)
            check_provider(module, provider)
            module = provider
        if module.name in seen:
            return
        seen.add(module.name)   # (before its imports: modules may use each other)
        for dependency in module.imports:
            visit(dependency)
        order.append(module)

    for name in requested:
        visit(name)
    return order


@cache
def _constants() -> dict[str, str]:
    """What every module may read: the bind groups' and bindings' numbers, the numbering of
    light kinds and normalisations, the size of the table of powers, and the solid textures'
    buffer layout and kinds."""
    return {**wgsl_numbers(),
            "LIGHT_KINDS": layout.wgsl_constants(layout.LIGHT_KINDS),
            "NORMALISE_MODES": layout.wgsl_constants(layout.NORMALISE_MODES),
            "POWER_TABLE_SIZE": str(POWER_TABLE_SIZE),
            "TEXTURE_LAYOUT": layout.wgsl_constants(layout.TEXTURE_LAYOUT) + "\n" +
            layout.wgsl_constants({f"TEXTURE_{kind.upper()}": number + 1
                                   for number, kind in enumerate(TEXTURE_KINDS)}),
            "RAY_OFFSET_SHARE": f"{RAY_OFFSET_SHARE:.10f}",
            "TEXTURE_HEAD_WORDS": str(layout.TEXTURE_HEAD_FLOATS // 4)}


def compose(requested: Sequence[str], substitutions: Mapping[str, str],
            choices: Mapping[str, str] | None = None) -> str:
    """The WGSL of the modules asked for and what they import (interfaces' providers as
    `choices` names them), substituted."""
    modules = composed_modules(requested, choices)
    text = "\n".join(module.text for module in modules)
    values = {**substitutions, **_constants()}
    text = _PLACEHOLDER.sub(lambda match: values.get(match.group(1), match.group(0)), text)
    left = sorted(set(_PLACEHOLDER.findall(text)))
    if left:
        where = [module.path.name for module in modules
                 if any("{{" + key + "}}" in module.text for key in left)]
        raise ShaderError(f"placeholders left unsubstituted in {', '.join(where)}: "
                          + ", ".join("{{" + key + "}}" for key in left))
    return text
