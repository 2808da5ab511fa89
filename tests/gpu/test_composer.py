"""WGSL composition: modules found wherever the package lives, each import resolved once,
interfaces met by every provider, and nothing left unsubstituted."""

from __future__ import annotations

import dataclasses
import re

import pytest

from wgshade.gpu import composer, techniques
from wgshade.gpu.composer import ShaderError, compose, composed_modules, wgsl_module


def test_the_shaders_are_found_wherever_the_package_lives():
    """From a wheel they come as package data (wgshade/wgsl/PART/); in a source tree from
    wgsl/PART/."""
    from importlib import resources

    names = composer.module_names()
    assert {"common", "illumination", "flat", "normalise", "trace", "radiosity"} <= set(names)
    for name in names:
        module = wgsl_module(name)
        assert module.interface or "fn " in module.text or "struct " in module.text, name
    if "site-packages" in composer.__file__:
        shipped = {path.name for folder in resources.files("wgshade.wgsl").iterdir()
                   if folder.is_dir() for path in folder.iterdir()}
        assert {f"{name}.wgsl" for name in names} <= shipped


def test_every_import_names_a_module_and_every_provider_meets_its_interface():
    for name in composer.module_names():
        module = wgsl_module(name)
        for imported in module.imports:
            wgsl_module(imported)   # raises for a name with no file
        for interface in module.provides:
            declared = wgsl_module(interface)
            assert declared.interface, f"{name} provides {interface}, which is no interface"
            composer.check_provider(declared, module)


def test_interfaces_name_their_default_and_something_to_provide():
    interfaces = [wgsl_module(name) for name in composer.module_names()
                  if wgsl_module(name).interface]
    assert {module.name for module in interfaces} >= {"rays", "lit", "surface_ids", "pixel_runs",
                                                      "pixel_source", "lighting_bindings"}
    for interface in interfaces:
        assert interface.functions or interface.structs or interface.variables
        if interface.default:
            assert interface.name in wgsl_module(interface.default).provides


def test_each_module_is_composed_once_after_what_it_imports():
    modules = [module.name for module in composed_modules(techniques.FLAT.modules + ("fragment",))]
    assert len(modules) == len(set(modules))
    position = {name: index for index, name in enumerate(modules)}
    assert position["common"] < position["flat"] and position["physical"] < position[
        "illumination"] < position["flat"]
    # the raster modes cast no rays: the rays interface falls back on its default
    assert "untraced" in modules and "trace" not in modules and "lit_colour" in modules


def test_a_choice_picks_the_provider_of_an_interface():
    chosen = {module.name for module in composed_modules(
        techniques.DEFERRED_OUTPUT, {"rays": "trace", "pixel_runs": "pixel_quads"})}
    assert {"trace", "bvh", "solids", "pixel_quads", "deferred_lighting"} <= chosen
    assert not chosen & {"untraced", "pixel_words", "common"}
    with pytest.raises(ShaderError, match="pixel_source"):
        composed_modules(("normalise",))   # it has no default: the output pass must name it


def test_a_placeholder_left_over_is_an_error_naming_the_file():
    with pytest.raises(ShaderError, match=r"normalise\.wgsl.*\{\{STRUCTS\}\}|\{\{STRUCTS\}\}"):
        compose(techniques.COLOUR_OUTPUT, {})
    text = compose(techniques.COLOUR_OUTPUT, {"STRUCTS": "// structs"})
    assert not re.search(r"\{\{\w+\}\}", text)


def test_a_provider_that_breaks_its_interface_is_refused():
    rays, untraced = wgsl_module("rays"), wgsl_module("untraced")
    changed = dataclasses.replace(untraced, text=untraced.text.replace(
        "fn reflected(point: vec3f, normal: vec3f, local: vec3f) -> vec3f",
        "fn reflected(point: vec3f, normal: vec3f) -> vec3f"))
    with pytest.raises(ShaderError, match="reflected"):
        composer.check_provider(rays, changed)
    renamed = dataclasses.replace(untraced, text=untraced.text.replace("struct Seen", "struct S"))
    with pytest.raises(ShaderError, match="Seen"):
        composer.check_provider(rays, renamed)
    silent = dataclasses.replace(untraced, provides=())
    with pytest.raises(ShaderError, match="does not say"):
        composer.check_provider(rays, silent)


def test_every_binding_is_declared_once_and_every_declared_one_is_bound_somewhere():
    """Binding numbers come from gpu/bindings.py alone: the WGSL reads them as placeholders
    (a literal number would be a second declaration), and a declared binding no shader reads
    is a stale one."""
    from wgshade.gpu.bindings import BIND_GROUPS, group_entries

    used = set()
    for name in composer.module_names():
        text = wgsl_module(name).text
        assert not re.search(r"@(group|binding)\(\s*\d", text), name
        declarations = re.findall(
            r"@group\(\{\{(\w+)\}\}\)\s*@binding\(\{\{(\w+)\.(\w+)\}\}\)", text)
        assert len(declarations) == text.count("@binding("), name
        for group, group_again, binding in declarations:
            assert group == group_again and group in BIND_GROUPS, (name, group, group_again)
            BIND_GROUPS[group].number(binding)   # raises for one not declared
            used.add((group, binding))
    declared = {(group, binding) for group, declared_group in BIND_GROUPS.items()
                for binding, _ in declared_group.bindings}
    assert used == declared, declared ^ used
    with pytest.raises(KeyError, match="no binding"):
        group_entries("output", {"pixel": object()})
    numbers = [BIND_GROUPS["output"].number(name) for name, _ in BIND_GROUPS["output"].bindings]
    assert numbers == list(range(len(numbers)))
