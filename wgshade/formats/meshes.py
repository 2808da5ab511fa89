"""Mesh files (OBJ, PLY, STL, glTF, OFF, ...) read through trimesh, with their materials."""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, replace

import numpy as np

from wgshade.geometry.mesh import GeometryWarning, transform_mesh
from wgshade.scene.errors import InputError
from wgshade.scene.materials import Material
from wgshade.scene.objects import Mesh, Object


def trimesh_arrays(mesh: object) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Vertices, faces and the normals only if the source carried them, unchecked."""
    cache = getattr(getattr(mesh, "_cache", None), "cache", {})
    normals = mesh.vertex_normals if "vertex_normals" in cache else None  # type: ignore[attr-defined]
    return (np.asarray(mesh.vertices), np.asarray(mesh.faces),  # type: ignore[attr-defined]
            None if normals is None else np.asarray(normals))


def mesh_from_trimesh(mesh: object, name: str = "") -> Mesh:
    """A Mesh from a trimesh.Trimesh, keeping the normals only if the source carried them, and
    its vertex or face colours where they vary."""
    return merge_parts([FilePart.from_visual(*trimesh_arrays(mesh), getattr(mesh, "visual", None))],
                       name)


@dataclass
class FilePart:
    """One triangle mesh of a file, placed by the file's scene graph, with its trimesh visual
    (colours, material) or None, and its vertex colours where they vary over it."""

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None
    visual: object = None
    colours: np.ndarray | None = None
    uvs: np.ndarray | None = None

    @classmethod
    def from_visual(cls, vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None,
                 visual: object) -> FilePart:
        """The part with its visual's texture coordinates, and its vertex or face colours
        where they vary (one colour for all is a material: see materials.file_material).
        Face colours are given to each face's own corners, unmerged; they share their points'
        averaged normals still."""
        kind = getattr(visual, "kind", None)
        if kind == "vertex":
            colours = np.asarray(visual.vertex_colors)[:, :3]  # type: ignore[attr-defined]
            if not np.all(colours == colours[0]):
                return cls(vertices, faces, normals, visual, colours)
        elif kind == "face":
            colours = np.asarray(visual.face_colors)[:, :3]  # type: ignore[attr-defined]
            if not np.all(colours == colours[0]):
                corners = np.asarray(faces).reshape(-1)
                return cls(np.asarray(vertices)[corners], np.arange(len(corners)).reshape(-1, 3),
                           None if normals is None else np.asarray(normals)[corners], visual,
                           np.repeat(colours, 3, axis=0))
        uvs = getattr(visual, "uv", None)
        if uvs is not None and np.asarray(uvs).shape == (len(vertices), 2):
            return cls(vertices, faces, normals, visual, uvs=np.asarray(uvs, np.float64))
        return cls(vertices, faces, normals, visual)


def read_mesh_parts(path: str) -> list[FilePart]:
    """Every triangle mesh of a file trimesh reads (OBJ, PLY, STL, GLB, ...), unchecked."""
    if os.path.isdir(path):
        raise InputError(f"{path}: is a directory, not a mesh file")
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such mesh file")
    if not os.access(path, os.R_OK):
        raise InputError(f"{path}: mesh file is not readable")
    import trimesh

    try:
        loaded = trimesh.load(path, process=False)
    except Exception as error:  # trimesh raises many kinds for broken files
        raise InputError(f"{path}: cannot read mesh ({type(error).__name__}: {error})") from None
    parts: list[FilePart] = []
    if isinstance(loaded, trimesh.Scene):
        for node in loaded.graph.nodes_geometry:
            transform, geometry_name = loaded.graph[node]
            geometry = loaded.geometry[geometry_name]
            if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
                continue
            parts.append(FilePart.from_visual(
                *transform_mesh(*trimesh_arrays(geometry), transform), geometry.visual))
    elif isinstance(loaded, trimesh.Trimesh) and len(loaded.faces):
        parts.append(FilePart.from_visual(*trimesh_arrays(loaded), loaded.visual))
    elif isinstance(loaded, trimesh.PointCloud):
        strips = _ply_triangle_strips(loaded)
        if strips is not None:
            parts.append(FilePart(np.asarray(loaded.vertices), strips, None, None))
    if not parts:
        raise InputError(f"{path}: the file holds no triangle mesh")
    return parts


def load_mesh_file(path: str, crease: float | None = None) -> Mesh:
    """A mesh file's parts merged into one mesh, with their vertex colours; where the file has
    no normals, averaged within `crease` degrees (None: across every edge). Its materials are
    not read: a file that has them says so (load_mesh_objects reads them)."""
    parts = read_mesh_parts(path)
    if any(part.colours is None and getattr(part.visual, "kind", None) is not None
           for part in parts):
        warnings.warn(f"{path}: its materials are not read here: "
                      f"{'its ' + str(len(parts)) + ' parts are' if len(parts) > 1 else 'it is'}"
                      " drawn as one mesh", GeometryWarning, stacklevel=3)
    return merge_parts(parts, path, crease)


def load_mesh_objects(path: str, crease: float | None = None) -> list[Object]:
    """A mesh file as objects: its parts with one material each (MTL, glTF metallic-roughness,
    or one colour for all vertices or faces, as wgshade.formats.mesh_materials maps them), merged where
    they share one; parts with none in the default material; colours that vary over a part
    as its vertex colours; base-colour textures over the part's texture coordinates. What is
    not drawn (a texture without coordinates) is named in one warning."""
    from wgshade.formats.mesh_materials import file_material

    groups: dict[tuple[object, ...], tuple[Material, list[FilePart]]] = {}
    uncovered = 0   # parts with a texture and no texture coordinates to put it on
    for part in read_mesh_parts(path):
        material = file_material(part.visual) or Material()
        if material.texture is not None and part.uvs is None:
            uncovered += 1
            material = replace(material, texture=None)
        key = (material.ambient, material.diffuse, material.specular, material.specpow,
               id(material.texture) if material.texture is not None else None)
        groups.setdefault(key, (material, []))[1].append(part)
    if uncovered:
        warnings.warn(f"{path}: {uncovered} textured part(s) have no texture coordinates: "
                      "drawn in their materials' colours alone", GeometryWarning, stacklevel=3)
    objects = []
    for material, members in groups.values():
        name = f"{path}:{material.name}" if material.name and len(groups) > 1 else path
        objects.append(Object(merge_parts(members, name, crease), material))
    return objects


def _ply_triangle_strips(cloud: object) -> np.ndarray | None:
    """The triangles of a PLY file's `tristrips` element (trimesh reads only `face`), or None."""
    raw = getattr(cloud, "metadata", {}).get("_ply_raw", {})
    strips = raw.get("tristrips", {}).get("data", {}).get("vertex_indices")
    if strips is None:
        return None
    rows = [np.asarray(row, np.int64).reshape(-1) for row in
            (strips if strips.dtype == object else np.atleast_2d(strips))]
    return triangles_from_strips(np.concatenate([np.append(row, -1) for row in rows]))


def triangles_from_strips(indices: np.ndarray) -> np.ndarray:
    """Triangles of strips laid end to end, -1 ending a strip: corners i, i+1, i+2, every
    second one turned round to keep the winding; the zero-area joins strips use are left out."""
    indices = np.asarray(indices, np.int64)
    a, b, c = indices[:-2], indices[1:-1], indices[2:]
    position = np.arange(len(indices))
    last_restart = np.maximum.accumulate(np.where(indices < 0, position, -1))
    odd = ((position - last_restart - 1)[:-2] % 2) == 1
    keep = (a >= 0) & (b >= 0) & (c >= 0) & (a != b) & (b != c) & (a != c)
    triangles = np.column_stack([a, np.where(odd, c, b), np.where(odd, b, c)])
    return triangles[keep]


def merge_parts(parts: list[FilePart], name: str, crease: float | None = None) -> Mesh:
    """One mesh of the parts; normals kept where every part has them, colours where any has
    (white for the others), texture coordinates where all have them."""
    if len(parts) == 1:
        part = parts[0]
        return Mesh(part.vertices, part.faces, part.normals, name=name, crease=crease,
                    colours=part.colours, uvs=part.uvs)
    offsets = np.cumsum([0] + [len(part.vertices) for part in parts[:-1]])
    normals = None
    if all(part.normals is not None for part in parts):
        normals = np.concatenate([part.normals for part in parts])  # type: ignore[misc]
    colours = None
    if any(part.colours is not None for part in parts):
        colours = np.concatenate([part.colours if part.colours is not None
                                  else np.ones((len(part.vertices), 3)) for part in parts])
    uvs = None
    if all(part.uvs is not None for part in parts):
        uvs = np.concatenate([part.uvs for part in parts])  # type: ignore[misc]
    return Mesh(np.concatenate([part.vertices for part in parts]),
                np.concatenate([part.faces.astype(np.int64) + offset
                                for part, offset in zip(parts, offsets)]),
                normals, name=name, crease=crease, colours=colours, uvs=uvs)
