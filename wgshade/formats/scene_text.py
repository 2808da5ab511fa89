"""A Scene written in the scene language (wgshade.formats.rayfile reads it back to the same pictures).

Objects are written as `triangles` blocks of their vertices, the normals they are shaded with,
and their faces, so that any scene (a tessellated sphere, a mesh file, one built in Python)
comes back as drawn. What the language cannot hold is left out and said so in a comment: a
mesh's vertex colours and textures, polygons wider than a triangle (flat mode lights each
triangle of them on its own), a calibrated camera's principal point.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

import numpy as np

from wgshade.formats.rayshade.language import STATEMENT_WORDS
from wgshade.geometry.mesh import vertex_normals
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Scene
from wgshade.scene.options import RenderOptions


def _numbers(values: Iterable[float]) -> str:
    return " ".join(repr(float(value)) for value in values)


def _light(light: Light) -> str:
    colour = _numbers(light.colour)
    if light.direction is not None:
        text = f"light {colour} directional {_numbers(light.direction)}"
    elif light.spot_direction is not None:
        assert light.position is not None
        target = np.add(light.position, light.spot_direction)
        text = (f"light {colour} spot {_numbers(light.position)} {_numbers(target)} "
                f"{light.spot_power!r}")
        if light.spot_cone is not None:
            text += f" {_numbers(light.spot_cone)}"
    else:
        assert light.position is not None
        text = f"light {colour} point {_numbers(light.position)}"
        if tuple(light.attenuation) != (1.0, 0.0, 0.0):
            text += f" attenuate {_numbers(light.attenuation)}"
    return text + ("" if light.shadows else " noshadow")


def _surface(name: str, material: Material) -> str:
    lines = [f"surface {name}",
             f"    ambient {_numbers(material.ambient)}",
             f"    diffuse {_numbers(material.diffuse)}",
             f"    specular {_numbers(material.specular)}",
             f"    specpow {material.specpow!r}"]
    if material.reflect:
        lines.append(f"    reflect {material.reflect!r}")
    if material.transp:
        lines.append(f"    transp {material.transp!r}")
        lines.append(f"    body {_numbers(material.body)}")
        lines.append(f"    extinct {material.extinct!r}")
    if material.index != 1.0:
        lines.append(f"    index {material.index!r}")
    if not material.shadowed:
        lines.append("    noshadow")
    if material.roughness != Material().roughness:
        lines.append(f"    roughness {material.roughness!r}")
    if material.conductor is not None:
        lines.append(f"    conductor {_numbers(material.conductor[0])} "
                     f"{_numbers(material.conductor[1])}")
    if max(material.emit) > 0.0:
        lines.append(f"    emit {_numbers(material.emit)}")
    return "\n".join(lines)


def _options(options: RenderOptions) -> list[str]:
    default = RenderOptions()
    lines = [f"shading {options.mode}", f"specular {options.specular}",
             f"specpower {options.power}", f"model {options.model}",
             f"fresnel {options.fresnel}", f"viewer {options.viewer}",
             f"interpolation {options.interpolation}", f"normalise {options.normalise}"]
    if options.gamma != default.gamma:
        lines.append(f"gamma {options.gamma!r}")
    if options.samples != default.samples or options.jitter != default.jitter:
        lines.append(f"sample {options.samples} {'jitter' if options.jitter else 'nojitter'}")
    if options.maxdepth != default.maxdepth:
        lines.append(f"maxdepth {options.maxdepth}")
    if tuple(options.cutoff) != tuple(default.cutoff):
        lines.append(f"cutoff {_numbers(options.cutoff)}")
    if options.radiosity:
        lines.append("radiosity" + (f" {options.patch_size!r}" if options.patch_size else ""))
    return lines


def scene_text(scene: Scene, title: str = "") -> str:
    camera = scene.camera
    lines = [f"/* {title or 'a scene'}, written by wgshade */", ""]
    lines += _options(scene.options)
    lines += ["", f"eyep {_numbers(camera.eye)}", f"lookp {_numbers(camera.look)}",
              f"up {_numbers(camera.up)}",
              f"fov {camera.fov!r}" + (f" {camera.vfov!r}" if camera.vfov is not None else ""),
              f"screen {camera.width} {camera.height}"]
    if camera.orthographic:
        lines.append("projection orthographic"
                     + (f" {camera.view_height!r}" if camera.view_height is not None else ""))
    if camera.principal is not None:
        lines.append(f"/* not written: the principal point {camera.principal} */")
    lines += [f"background {_numbers(scene.background)}",
              f"light {_numbers(scene.ambient)} ambient"]
    lines += [_light(light) for light in scene.lights]
    surfaces: dict[str, Material] = {}
    for index, obj in enumerate(scene.objects):
        mesh = obj.mesh
        name = obj.material.name
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name in STATEMENT_WORDS or (
                name in surfaces and surfaces[name] != obj.material):
            name = f"surface{index}"
        if name not in surfaces:
            surfaces[name] = obj.material
            lines += ["", _surface(name, obj.material)]
        left_out = [what for what, present in (
            ("vertex colours", mesh.colours is not None),
            ("texture", obj.material.texture is not None),
            ("polygons (written as their triangles)", mesh.face_polygon is not None))
            if present]
        if left_out:
            lines.append(f"/* {mesh.name or 'object'}: not written: {', '.join(left_out)} */")
        lines.append(f"triangles {name}")
        normals = vertex_normals(mesh)
        for vertex, normal in zip(mesh.vertices, normals):
            lines.append(f"    v {_numbers(vertex)} n {_numbers(normal)}")
        for face in mesh.faces:
            lines.append(f"    t {face[0]} {face[1]} {face[2]}")
        lines.append("end")
    return "\n".join(lines) + "\n"
