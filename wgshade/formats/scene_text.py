"""A Scene written in the scene language (wgshade.formats.rayfile reads it back to the same pictures).

Objects are written as `triangles` blocks of their vertices, the normals they are shaded with,
and their faces (and a primitive's exact shape, which the trace mode's rays meet), so that any
scene (a tessellated sphere, a mesh file, one built in Python) comes back as drawn; a single planar polygon that `poly` builds again exactly is written as
`poly`; CSG solids as their `union`, `intersect` and `difference` blocks. What the language
cannot hold is left out and said so in a comment: a mesh's vertex colours, face colours and
image textures and colour maps (solid textures are written after their objects, each with
its own transform; so mount, which needs one, is left out; cloud's ray space is its point's), the polygons of a mesh of several (written as their triangles: flat mode lights
each triangle on its own, and the wire frame draws their diagonals), an object's `cull`, a
spot light's attenuation, a calibrated camera's principal point, and the options that have
no statement (the wire frame's, radiosity's residual and element cut).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from wgshade.formats.rayshade.language import NEW_SURFACE, RAYSHADE_EPSILON, STATEMENT_WORDS
from wgshade.geometry import primitives
from wgshade.geometry.mesh import vertex_normals
from wgshade.scene.atmosphere import Atmosphere, Fog, Mist
from wgshade.scene.errors import InputError
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.objects import Csg, Mesh, Object, Scene
from wgshade.scene.options import RenderOptions
from wgshade.scene.textures import COLORMAP_KINDS, SolidTexture


def _numbers(values: Iterable[float]) -> str:
    return " ".join(repr(float(value)) for value in values)


def _area(lights: Sequence[Light]) -> str | None:
    """The `area` statement that makes these lights (one area light's, in the parser's order:
    its cells row by row), or None where they are not one."""
    first = lights[0]
    assert first.cell is not None and first.position is not None
    step_u, step_v = (np.asarray(edge) for edge in first.cell)
    corner = np.asarray(first.position) - 0.5 * (step_u + step_v)
    for count_u in range(1, len(lights) + 1):
        if len(lights) % count_u:
            continue
        count_v = len(lights) // count_u
        expected = [corner + (i + 0.5) * step_u + (j + 0.5) * step_v
                    for j in range(count_v) for i in range(count_u)]
        if all(np.allclose(light.position, point, rtol=1e-12, atol=1e-12)
               for light, point in zip(lights, expected)):
            colour = _numbers(np.asarray(first.colour) * len(lights))
            return (f"light {colour} area {_numbers(corner)}  "
                    f"{_numbers(corner + count_u * step_u)} {count_u}  "
                    f"{_numbers(corner + count_v * step_v)} {count_v}"
                    + ("" if first.shadows else " noshadow"))
    return None


def _lights(lights: Sequence[Light]) -> list[str]:
    """Each light's statement; the lights of an area light (one cell, colour and shadows)
    again as their one `area` statement."""
    lines: list[str] = []
    index = 0
    while index < len(lights):
        light = lights[index]
        end = index + 1
        if light.cell is not None:
            while end < len(lights) and (lights[end].cell, lights[end].colour,
                                         lights[end].shadows) == (light.cell, light.colour,
                                                                  light.shadows):
                end += 1
            area = _area(lights[index:end])
            if area is not None:
                lines.append(area)
                index = end
                continue
            end = index + 1
        lines.append(_light(light))
        index = end
    return lines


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
        if tuple(light.attenuation) != (1.0, 0.0, 0.0):
            text += f" /* not written: its attenuation {_numbers(light.attenuation)} */"
    elif light.radius > 0.0 and tuple(light.attenuation) == (1.0, 0.0, 0.0):
        assert light.position is not None
        text = f"light {colour} extended {light.radius!r} {_numbers(light.position)}"
    else:
        assert light.position is not None
        text = f"light {colour} point {_numbers(light.position)}"
        if light.radius > 0.0:
            text += f" /* not written: its radius {light.radius!r} */"
        if light.cell is not None:
            text += " /* not written: its area light's cell */"
        if tuple(light.attenuation) != (1.0, 0.0, 0.0):
            text += f" attenuate {_numbers(light.attenuation)}"
    return text + ("" if light.shadows else " noshadow")


def _surface(name: str, material: Material) -> str:
    """The surface statement: every property that differs from a new `surface`'s (black,
    specpow 15), colours and specpow always."""
    specpow = material.specpow
    lines = [f"surface {name}",
             f"    ambient {_numbers(material.ambient)}",
             f"    diffuse {_numbers(material.diffuse)}",
             f"    specular {_numbers(material.specular)}"]
    if specpow < RAYSHADE_EPSILON and max(material.specular) > 0.0:
        # A file's specpow below Rayshade's epsilon has no highlight; the API's is cos^n.
        lines.append(f"    specpow {RAYSHADE_EPSILON!r}  /* the API's specpow {specpow!r}: cos^n, "
                     "n as near 0 as a file's highlight goes */")
    else:
        lines.append(f"    specpow {specpow!r}")
    new = NEW_SURFACE
    for field in ("reflect", "transp", "index", "extinct", "roughness"):
        if getattr(material, field) != getattr(new, field):
            lines.append(f"    {field} {getattr(material, field)!r}")
    if tuple(material.body) != tuple(new.body):
        lines.append(f"    body {_numbers(material.body)}")
    if (material.translucency, tuple(material.translucent), material.stexp) != (
            new.translucency, tuple(new.translucent), new.stexp):
        lines.append(f"    translu {material.translucency!r} {_numbers(material.translucent)} "
                     f"{material.stexp!r}")
    if not material.shadowed:
        lines.append("    noshadow")
    if material.conductor is not None:
        lines.append(f"    conductor {_numbers(material.conductor[0])} "
                     f"{_numbers(material.conductor[1])}")
    if max(material.emit) > 0.0:
        lines.append(f"    emit {_numbers(material.emit)}")
    return "\n".join(lines)


def _atmosphere(atmosphere: Atmosphere) -> str:
    """The atmosphere statement: its index (a whole number, as Rayshade reads it) and effects."""
    words = ["atmosphere", f"{atmosphere.index!r}"]
    for effect in atmosphere.effects:
        if isinstance(effect, Fog):
            words.append(f"fog {_numbers(effect.colour)} {_numbers(effect.trans)}")
        elif isinstance(effect, Mist):
            words.append(f"mist {_numbers(effect.colour)} {_numbers(effect.trans)} "
                         f"{effect.zero!r} {effect.scale!r}")
        else:
            words.append(f"fogdeck {effect.altitude!r} {effect.offset!r} "
                         f"{_numbers(effect.scale)} {effect.chaos_scale!r} {effect.octaves} "
                         f"{_numbers(effect.colour)} {_numbers(effect.trans)}")
    return " ".join(words)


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
    left_out = [f"{name} {getattr(options, name)!r}" for name in (
        "all_edges", "wire_colour", "line_width", "residual", "elements")
        if getattr(options, name) != getattr(default, name)]
    if not options.radiosity and options.patch_size is not None:
        left_out.append(f"patch_size {options.patch_size!r}")
    if left_out:
        lines.append(f"/* not written (no statement holds them): {', '.join(left_out)} */")
    return lines


def _as_polygon(mesh: Mesh) -> np.ndarray | None:
    """The corners of the single planar polygon that the mesh is, where `poly` over them
    builds this very mesh again (its vertices, fan, normals), else None."""
    if mesh.face_polygon is None or np.any(mesh.face_polygon != 0):
        return None
    faces = mesh.faces
    corners = np.concatenate([faces[:1, 0], faces[:, 1], faces[-1:, 2]])
    if len(np.unique(corners)) != len(mesh.vertices):
        return None
    points = mesh.vertices[corners]
    try:
        again = primitives.polygon(points)
    except InputError:
        return None
    same = (np.array_equal(again.vertices, mesh.vertices[corners])
            and np.array_equal(corners[again.faces], faces)
            and np.array_equal(again.normals, vertex_normals(mesh)[corners]))
    return points if same else None


def _texture(texture: SolidTexture, surface_name: str | None) -> str:
    """A solid texture after its object (written in world coordinates): its kind, surface and
    values, and its own transform, the inverse of its world-to-texture matrix (row vectors,
    as Rayshade's `transform` takes them)."""
    matrix = np.linalg.inv(texture.to_texture)
    words = ["texture", texture.kind] + ([_numbers(texture.values)] if texture.values else [])
    words += [surface_name] if surface_name else []   # (checker SURFACE, blotch MIX SURFACE)
    return (" ".join(words) + f" transform {_numbers(matrix[:3, :3].T.ravel())} "
            f"{_numbers(matrix[:3, 3])}")


def _object(index: int, obj: Object, name: str, texture_surfaces: list[str]) -> list[str]:
    mesh = obj.mesh
    # (read back, a plane's quad is sized to the scene again, as it was)
    plane = mesh.shape is not None and mesh.shape.kind == "plane" and mesh.name == "plane"
    polygon = _as_polygon(mesh) if mesh.shape is None or mesh.shape.kind == "poly" else None
    left_out = [what for what, present in (
        ("vertex colours", mesh.colours is not None),
        ("face colours", mesh.face_colours is not None),
        ("texture", obj.material.texture is not None),
        ("colour maps", any(texture.colormap is not None for texture in obj.material.textures)),
        ("mapped textures (stripe and image)", any(texture.mapping is not None
                                         for texture in obj.material.textures)),
        ("mount textures", any(texture.kind in COLORMAP_KINDS
                               for texture in obj.material.textures)),
        ("cloud's ray space", any(texture.kind == "cloud" and not np.allclose(
            texture.to_ray, np.linalg.inv(texture.to_texture))
            for texture in obj.material.textures)),
        ("polygons (written as their triangles)", mesh.face_polygon is not None
         and polygon is None and not plane
         and len(np.unique(mesh.face_polygon)) < len(mesh.faces)),
        (f"cull {obj.cull}", obj.cull is not None))
        if present]
    lines = [f"/* object {index} ({mesh.name or 'mesh'}): not written: {', '.join(left_out)} */"
             ] if left_out else []
    surfaces = iter(texture_surfaces)
    # (a texture that needs a colour map cannot be written without one)
    textures = [_texture(texture, next(surfaces) if texture.surface is not None else None)
                for texture in obj.material.textures]
    # (a mapped texture, or one that needs a colour map, is not written)
    textures = [text for text, texture in zip(textures, obj.material.textures)
                if texture.mapping is None and texture.kind not in COLORMAP_KINDS]
    if polygon is not None:
        return lines + [f"poly {name} " + "  ".join(_numbers(point) for point in polygon)
                        ] + textures
    if plane:
        assert mesh.shape is not None
        point, normal = mesh.shape.to_world[:3, 3], mesh.shape.to_world[:3, 2]
        return lines + [f"plane {name} {_numbers(point)}  {_numbers(normal)}"] + textures
    lines.append(f"triangles {name}")
    normals = vertex_normals(mesh)
    for vertex, normal in zip(mesh.vertices, normals):
        lines.append(f"    v {_numbers(vertex)} n {_numbers(normal)}")
    for face in mesh.faces:
        lines.append(f"    t {face[0]} {face[1]} {face[2]}")
    if mesh.shape is not None:
        lines.append(f"    shape {mesh.shape.kind} {_numbers([mesh.shape.parameter])} "
                     f"{_numbers(mesh.shape.to_world[:3].ravel())}")
    lines.append("end")
    return lines + textures


def _solid(solid: Csg, written: Callable[[int], list[str]]) -> list[str]:
    """A CSG block: each operand one statement (an object, a list of objects, or a block of
    its own)."""
    lines = [solid.operation]
    for operand in solid.operands:
        if isinstance(operand, Csg):
            lines += _solid(operand, written)
        elif isinstance(operand, tuple):
            lines += ["list"] + [line for index in operand for line in written(index)] + ["end"]
        else:
            lines += written(operand)
    return lines + ["end"]


def scene_text(scene: Scene, title: str = "") -> str:
    camera = scene.camera
    lines = [f"/* {title or 'a scene'}, written by wgshade */", ""]
    lines += _options(scene.options)
    if scene.atmosphere is not None:
        lines.append(_atmosphere(scene.atmosphere))
    lines += ["", f"eyep {_numbers(camera.eye)}", f"lookp {_numbers(camera.look)}",
              f"up {_numbers(camera.up)}",
              f"fov {camera.fov!r}" + (f" {camera.vfov!r}" if camera.vfov is not None else ""),
              f"screen {camera.width} {camera.height}"]
    if camera.orthographic:
        lines.append("projection orthographic"
                     + (f" {camera.view_height!r}" if camera.view_height is not None else ""))
    if camera.aperture > 0.0:
        lines.append(f"aperture {camera.aperture!r}")
    if camera.focaldist is not None:
        lines.append(f"focaldist {camera.focaldist!r}")
    if camera.principal is not None:
        lines.append(f"/* not written: the principal point {camera.principal} */")
    lines += [f"background {_numbers(scene.background)}",
              f"light {_numbers(scene.ambient)} ambient"]
    lines += _lights(scene.lights)
    surfaces: dict[str, Material] = {}

    def surface_name(material: Material, fallback: str) -> str:
        name = material.name
        if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name in STATEMENT_WORDS or (
                name in surfaces and surfaces[name] != material):
            name = fallback
        if name not in surfaces:
            surfaces[name] = material
            lines.extend(["", _surface(name, material)])
        return name

    names = []
    checker_names: list[list[str]] = []   # each object's checkers' surfaces
    for index, obj in enumerate(scene.objects):
        names.append(surface_name(obj.material, f"surface{index}"))
        checker_names.append([surface_name(texture.surface, f"surface{index}_{number}")
                              for number, texture in enumerate(obj.material.textures)
                              if texture.surface is not None])
    lines.append("")

    def written(index: int) -> list[str]:
        return _object(index, scene.objects[index], names[index], checker_names[index])

    # each solid where its first object stands (the order kept where its objects follow on)
    solid_of = {index: solid for solid in scene.solids for index in solid.objects()}
    done: set[int] = set()
    for index in range(len(scene.objects)):
        if index in done:
            continue
        if index in solid_of:
            lines += _solid(solid_of[index], written)
            done.update(solid_of[index].objects())
        else:
            lines += written(index)
    return "\n".join(lines) + "\n"
