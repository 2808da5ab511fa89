"""Meshes, objects, CSG solids and the Scene that holds them."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Literal, Union

import numpy as np

from wgshade.geometry.mesh import (
    checked_colours,
    checked_uvs,
    creased_normals,
    orient_by_normals,
    position_ids,
    validate_mesh,
)
from wgshade.scene.atmosphere import Atmosphere
from wgshade.scene.camera import Camera
from wgshade.scene.errors import RGB, InputError, _vec3
from wgshade.scene.lights import Light
from wgshade.scene.materials import Material
from wgshade.scene.options import RenderOptions
from wgshade.scene.shapes import Shape

# Bare mesh files' crease angle (degrees) where they carry no normals: a cube or a cylinder
# from a file keeps its edges, while faces of a coarse sphere (the notes' 344 polygons meet at
# about 20 degrees, an icosahedron's at 42) still share their normals.
MESH_FILE_CREASE = 60.0


@dataclass
class Mesh:
    """A triangle mesh: world-space vertices (V, 3), faces (F, 3) and optional vertex normals.

    Planar polygons are kept as such: `face_polygon` (F,) gives the polygon each triangle
    belongs to (a fan of consecutive faces; None: every triangle is its own polygon). Flat
    shading lights a polygon once, the wire frame draws its own edges, and scan-line
    interpolation runs over quads whole. `quads` (Q, 4) builds such a mesh from quads.
    A face with vertex normals is wound to agree with them (see `orient_by_normals`).

    Without normals, each vertex gets the notes' average of the unit normals of the faces
    round its point (corners at the same position are one point, as STL files store them).
    `crease` (degrees) keeps that average from crossing edges where faces meet at a sharper
    angle: the mesh's vertices are split there, and it carries the normals from then on.
    `colours` (V, 3): each vertex's own colour (0 to 1, or 8-bit), which scales the
    material's ambient and diffuse colours there, interpolated as the mode interpolates.
    `uvs` (V, 2): each vertex's texture coordinates for the material's `texture` (OBJ's
    convention: (0, 0) the image's bottom-left corner, repeating beyond 0..1).
    `face_colours` (F, 3): each face's own colour in flat shading, in place of the mean of
    its polygon's vertex colours (how radiosity shows its elements); the other modes draw
    the vertex colours.
    `shape`: the exact surface these triangles tessellate (a Rayshade primitive), which the
    trace mode's rays meet in their place where the mesh has no colours or texture
    coordinates (the triangles carry those).
    Coordinates are kept in float64; the renderer uploads them relative to the scene.
    """

    vertices: np.ndarray
    faces: np.ndarray
    normals: np.ndarray | None = None
    name: str = ""
    quads: np.ndarray | None = None
    face_polygon: np.ndarray | None = None
    crease: float | None = None
    colours: np.ndarray | None = None
    uvs: np.ndarray | None = None
    face_colours: np.ndarray | None = None
    shape: Shape | None = None

    def __post_init__(self) -> None:
        if self.quads is not None:
            self.quads = np.ascontiguousarray(self.quads, dtype=np.int64).reshape(-1, 4)
            self.faces = self.quads[:, [0, 1, 2, 0, 2, 3]].reshape(-1, 3)
            self.face_polygon = np.repeat(np.arange(len(self.quads)), 2)
        if self.face_polygon is not None:
            self.face_polygon = np.asarray(self.face_polygon, dtype=np.int64).reshape(-1)
            if len(self.face_polygon) != len(np.asarray(self.faces).reshape(-1, 3)):
                raise InputError(f"{self.name or 'mesh'}: face_polygon needs one polygon "
                                 "index per face")
        name = self.name or "mesh"
        vertex_count = len(np.asarray(self.vertices).reshape(-1, 3))
        if self.colours is not None:
            self.colours = checked_colours(self.colours, vertex_count, name)
        if self.uvs is not None:
            self.uvs = checked_uvs(self.uvs, vertex_count, name)
        if self.face_colours is not None:
            self.face_colours = checked_colours(self.face_colours,
                                                len(np.asarray(self.faces).reshape(-1, 3)),
                                                name, "face")
        self.vertices, self.faces, self.normals, kept, kept_vertices = validate_mesh(
            self.vertices, self.faces, self.normals, name)
        if kept_vertices is not None:
            self._keep_vertices(kept_vertices)
        if self.face_polygon is not None and kept is not None:
            self.face_polygon = self.face_polygon[kept]
        if self.face_colours is not None and kept is not None:
            self.face_colours = self.face_colours[kept]
        if self.quads is not None and len(self.faces) != 2 * len(self.quads):
            self.quads = None  # a degenerate half was dropped: no longer a mesh of quads
        if self.crease is not None:
            if not (math.isfinite(self.crease) and 0.0 <= self.crease <= 180.0):
                raise InputError(f"{self.name or 'mesh'}: crease must be an angle of 0 to 180 "
                                 f"degrees, got {self.crease!r}")
            if self.normals is None:
                self.vertices, self.faces, self.normals, source = creased_normals(
                    self.vertices, self.faces, self.crease)
                self._keep_vertices(source)
                self.quads = None  # its corners were numbered before the split
        if self.normals is not None:
            self.faces = orient_by_normals(self.vertices, self.faces, self.normals)

    def _keep_vertices(self, source: np.ndarray) -> None:
        """The per-vertex data that rides with the vertices, for vertices taken from `source`."""
        if self.colours is not None:
            self.colours = self.colours[source]
        if self.uvs is not None:
            self.uvs = self.uvs[source]

    @functools.cached_property
    def point_ids(self) -> np.ndarray:
        """Each vertex's point (geometry.position_ids): found once, for the normals, the
        closedness test and the wire frame's edges alike."""
        return position_ids(self.vertices)

    @classmethod
    def from_polygons(cls, vertices: np.ndarray, polygons: list[list[int]],
                      normals: np.ndarray | None = None, name: str = "",
                      colours: np.ndarray | None = None, uvs: np.ndarray | None = None
                      ) -> Mesh:
        """A mesh of planar polygons (each a list of at least 3 vertex indices), each cut
        into a fan of triangles from its first corner."""
        faces, owner = [], []
        for index, corners in enumerate(polygons):
            if len(corners) < 3:
                raise InputError(f"{name or 'mesh'}: polygon {index} has fewer than 3 corners")
            for k in range(1, len(corners) - 1):
                faces.append((corners[0], corners[k], corners[k + 1]))
                owner.append(index)
        return cls(vertices, np.array(faces, dtype=np.int64).reshape(-1, 3), normals, name,
                   face_polygon=np.array(owner, dtype=np.int64), colours=colours, uvs=uvs)

    def with_normals(self, normals: np.ndarray | None, crease: float | None = None) -> Mesh:
        """The same faces with other normals: given, or (None) averaged, within `crease`."""
        return Mesh(self.vertices, self.faces, normals, self.name,
                    face_polygon=self.face_polygon, crease=crease, colours=self.colours,
                    uvs=self.uvs, face_colours=self.face_colours)


@dataclass
class Object:
    """A mesh with its material. `cull` drops back faces; None means: when the mesh is closed."""

    mesh: Mesh
    material: Material = field(default_factory=Material)
    cull: bool | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.mesh, Mesh):
            kind = type(self.mesh).__name__
            hint = " (convert it with wgshade.mesh_from_trimesh(mesh))" \
                if type(self.mesh).__module__.startswith("trimesh") else ""
            raise InputError(f"Object needs a wgshade.Mesh, got a {kind}{hint}")
        if not isinstance(self.material, Material):
            raise InputError(f"Object's material must be a wgshade.Material, got a "
                             f"{type(self.material).__name__}")


CSG_OPERATIONS: tuple[str, ...] = ("union", "intersect", "difference")
# The most operations of one solid, once nested operations of one kind are merged (a ray's
# walk through a solid keeps a count for each: wgsl/trace/solids.wgsl's MAX_SOLID_OPERATIONS).
MAX_CSG_OPERATIONS = 64

CsgOperand = Union[int, tuple[int, ...], "Csg"]


def _is_index(value: object) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 0


@dataclass(frozen=True)
class Csg:
    """Rayshade's constructive solid geometry: the union, the intersection, or the difference
    (the first less all the others) of its operands, each an index into `scene.objects`, a
    tuple of them (Rayshade's `list`: one operand of several parts, such as a cylinder and the
    two discs that close it), or a nested Csg. A ray goes into or out of an operand where it
    meets it, as the normal there says (Rayshade's csg.c), so an operand must enclose space
    with its normals pointing out. The trace mode draws it exactly; the raster modes draw the
    union of its objects."""

    operation: Literal["union", "intersect", "difference"]
    operands: tuple[CsgOperand, ...]

    def __post_init__(self) -> None:
        if self.operation not in CSG_OPERATIONS:
            raise InputError(f"unknown CSG operation {self.operation!r}; choose one of "
                             f"{', '.join(CSG_OPERATIONS)}")
        operands = tuple(tuple(operand) if isinstance(operand, (list, tuple)) else operand
                         for operand in self.operands)
        object.__setattr__(self, "operands", operands)
        if len(operands) < 2:
            raise InputError(f"CSG {self.operation} needs at least two operands, got "
                             f"{len(operands)}")
        for operand in operands:
            if isinstance(operand, tuple):
                if not operand or not all(_is_index(index) for index in operand):
                    raise InputError(f"a CSG operand's list holds objects' indices, got "
                                     f"{operand!r}")
            elif not isinstance(operand, Csg) and not _is_index(operand):
                raise InputError(f"a CSG operand is an object's index, a tuple of them or a "
                                 f"Csg, got {operand!r}")

    def leaves(self) -> list[tuple[int, ...]]:
        """The objects of each operand that is not a Csg, in order (nested solids' too)."""
        return [leaf for operand in self.operands
                for leaf in (operand.leaves() if isinstance(operand, Csg) else
                             [operand if isinstance(operand, tuple) else (operand,)])]

    def objects(self) -> list[int]:
        """The indices of its objects, in order."""
        return [index for leaf in self.leaves() for index in leaf]

    def merged(self) -> Csg:
        """The same solid with nested operations of one kind made one (a union in a union, an
        intersection in an intersection, a difference first in a difference, a union
        subtracted), its leaves in the same order."""
        operands: list[CsgOperand] = []
        for position, operand in enumerate(self.operands):
            operand = operand.merged() if isinstance(operand, Csg) else operand
            if isinstance(operand, Csg) and (
                    operand.operation == self.operation != "difference"
                    or self.operation == "difference" and (
                        operand.operation == "difference" if position == 0
                        else operand.operation == "union")):
                operands += operand.operands
            else:
                operands.append(operand)
        return Csg(self.operation, tuple(operands))

    def operation_count(self) -> int:
        """How many operations it nests, itself included."""
        return 1 + sum(operand.operation_count() for operand in self.operands
                       if isinstance(operand, Csg))

    def renumbered(self, mapping: dict[int, int]) -> Csg:
        """The same solid over other indices: object i becomes mapping[i]."""
        return Csg(self.operation, tuple(
            operand.renumbered(mapping) if isinstance(operand, Csg) else
            tuple(mapping[index] for index in operand) if isinstance(operand, tuple) else
            mapping[operand] for operand in self.operands))


@dataclass
class Scene:
    """Everything in one picture. `ambient` is the notes' Ia, the global ambient light."""

    objects: list[Object] = field(default_factory=list)
    lights: list[Light] = field(default_factory=list)
    camera: Camera = field(default_factory=Camera)
    ambient: RGB = (1.0, 1.0, 1.0)
    background: RGB = (0.0, 0.0, 0.0)
    options: RenderOptions = field(default_factory=RenderOptions)
    # CSG solids over the objects (each object in one at most): exact in the trace mode
    solids: list[Csg] = field(default_factory=list)
    # Rayshade's atmosphere: the air's index of refraction and its fog, mist or fog decks
    atmosphere: Atmosphere | None = None

    def __post_init__(self) -> None:
        self.ambient = _vec3(self.ambient, "ambient light")
        self.background = _vec3(self.background, "background")
        self.check_solids()

    def check_solids(self) -> None:
        """Each solid's objects are the scene's, each in one solid at most, and at most
        MAX_CSG_OPERATIONS operations to a solid."""
        seen: set[int] = set()
        for solid in self.solids:
            if not isinstance(solid, Csg):
                raise InputError(f"scene.solids holds wgshade.Csg solids, got a "
                                 f"{type(solid).__name__}")
            operations = solid.merged().operation_count()
            if operations > MAX_CSG_OPERATIONS:
                raise InputError(f"a CSG solid of {operations} operations (nested ones of one "
                                 f"kind merged); at most {MAX_CSG_OPERATIONS} are supported")
            objects = solid.objects()
            for index in objects:
                if index >= len(self.objects):
                    raise InputError(f"CSG operand {index} is not an object of the scene "
                                     f"(it has {len(self.objects)})")
                if index in seen:
                    raise InputError(f"object {index} is in more than one CSG solid (or twice "
                                     "in one)")
                seen.add(index)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned world bounds of every object's vertices."""
        if not self.objects:
            return np.zeros(3), np.zeros(3)
        lows = [obj.mesh.vertices.min(axis=0) for obj in self.objects if len(obj.mesh.vertices)]
        highs = [obj.mesh.vertices.max(axis=0) for obj in self.objects if len(obj.mesh.vertices)]
        if not lows:
            return np.zeros(3), np.zeros(3)
        return np.min(lows, axis=0).astype(np.float64), np.max(highs, axis=0).astype(np.float64)
