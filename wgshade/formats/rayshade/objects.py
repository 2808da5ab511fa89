"""The scene language's objects: primitives, triangle lists and meshes, containers, CSG solids and
the transforms that follow them."""

from __future__ import annotations

import math
import os
from dataclasses import replace

import numpy as np

from wgshade.formats.meshes import load_mesh_file
from wgshade.formats.rayshade.language import (
    BLOCK_STATEMENTS,
    CONTAINERS,
    PRIMITIVES,
    STATEMENT_WORDS,
    SURFACE_SYNONYMS,
    TRANSFORMS,
    UNDRAWN_TEXTURES,
    FileSolid,
    Part,
)
from wgshade.formats.rayshade.reader import TokenReader
from wgshade.formats.rayshade.tokens import MAX_NESTING, ParseError, Token
from wgshade.formats.texture_images import read_texture_image
from wgshade.geometry import primitives
from wgshade.geometry.primitives import transformed
from wgshade.scene import shapes
from wgshade.scene.errors import InputError
from wgshade.scene.materials import Material
from wgshade.scene.objects import CSG_OPERATIONS, MAX_CSG_OPERATIONS, Csg, CsgOperand, Mesh
from wgshade.scene.textures import (
    COLORMAP_KINDS,
    IMAGE_COMPONENTS,
    MAPPINGS,
    ONE_CHANNEL_COMPONENTS,
    TEXTURE_KINDS,
    TEXTURE_VALUES,
    Mapping,
    SolidTexture,
    TextureImage,
)

# Rayshade refuses a scale factor smaller than this in size (yacc.y's "Degenerate scale").
DEGENERATE_SCALE = 1e-5
# The largest height field read (N x N heights: two triangles a cell, three corners each).
MAX_HEIGHT_FIELD = 2048


class ObjectReader(TokenReader):
    """The statements that make objects (parts), read within any statement."""

    def statement(self) -> None:
        raise NotImplementedError   # the parser's (parser.py): a container's statements


    # ----- objects

    def object(self, token: Token) -> list[Part]:
        self.depth += 1
        if self.depth > MAX_NESTING:
            raise ParseError(token, f"objects nested more than {MAX_NESTING} deep")
        keyword = token.text
        if keyword == "object":
            surface = self.surface_spec() or self.state.current_surfaces[-1]
            name = self.word("an object name")
            if name.text not in self.state.named:
                raise ParseError(name, f"unknown object {name.text!r}")
            parts = placed_anew([part.with_surface(surface)
                                  for part in self.state.named[name.text]])
        elif keyword in CONTAINERS:
            parts = self.container(token, self.surface_spec())
        else:
            surface = self.surface_spec() or self.state.current_surfaces[-1]
            parts = self.primitive(token, surface)
        self.depth -= 1
        return self.transforms(parts)

    def primitive(self, token: Token, surface: Material | None) -> list[Part]:
        keyword = token.text
        tess = self.tessellation
        try:
            if keyword == "sphere":
                radius = self.number("sphere radius")
                centre = self.vector("sphere centre")
                if tess.sphere_grid is not None:
                    mesh = primitives.uv_sphere(radius, centre, *tess.sphere_grid)
                else:
                    mesh = primitives.sphere(radius, centre, tess.sphere_subdivisions)
                mesh.shape = shapes.sphere_shape(radius, centre)
            elif keyword == "box":
                low, high = self.vector("box corner"), self.vector("box corner")
                mesh = primitives.box(low, high)
                mesh.shape = shapes.box_shape(low, high)
            elif keyword == "cylinder":
                radius = self.number("cylinder radius")
                base, apex = self.vector("cylinder base"), self.vector("cylinder apex")
                mesh = primitives.cylinder(radius, base, apex, tess.segments)
                mesh.shape = shapes.cone_shape(radius, base, radius, apex)
            elif keyword == "cone":
                base_radius = self.number("cone base radius")
                base = self.vector("cone base")
                apex_radius = self.number("cone apex radius")
                apex = self.vector("cone apex")
                mesh = primitives.cone(base_radius, base, apex_radius, apex, tess.segments)
                mesh.shape = shapes.cone_shape(base_radius, base, apex_radius, apex)
            elif keyword == "disc":
                radius = self.number("disc radius")
                centre, normal = self.vector("disc centre"), self.vector("disc normal")
                mesh = primitives.disc(radius, centre, normal, tess.segments)
                mesh.shape = shapes.disc_shape(radius, centre, normal)
            elif keyword == "torus":
                swept = self.number("torus swept radius")
                tube = self.number("torus tube radius")
                centre, normal = self.vector("torus centre"), self.vector("torus normal")
                mesh = primitives.torus(swept, tube, centre, normal, tess.segments)
                mesh.shape = shapes.torus_shape(swept, tube, centre, normal)
            elif keyword == "triangle":
                mesh = self.triangle(token)
            elif keyword == "triangleuv":
                mesh = self.triangle_uv(token)
            elif keyword in ("poly", "polygon"):
                points = []
                while self.at_number():
                    points.append(self.vector("polygon vertex"))
                mesh = primitives.polygon(np.array(points))
            elif keyword == "plane":
                point, normal = self.vector("plane point"), self.vector("plane normal")
                if np.linalg.norm(normal) == 0:
                    raise InputError("plane normal must not be zero")
                return [Part(None, surface, (point, normal))]
            elif keyword == "mesh":
                mesh = self.mesh_file()
            elif keyword == "triangles":
                mesh = self.triangle_list(token)
            elif keyword == "blob":
                threshold = self.number("blob threshold")
                balls = []
                while self.at_number():
                    balls.append([self.number("metaball strength"),
                                  self.number("metaball radius"),
                                  *self.vector("metaball centre")])
                mesh = primitives.blob(threshold, np.array(balls), tess.segments)
            else:  # heightfield
                mesh = self.height_field_file()
        except ParseError:
            raise
        except InputError as error:
            raise ParseError(token, str(error)) from None
        return [Part(mesh, surface)]

    def triangle(self, token: Token) -> Mesh:
        values = []
        while self.at_number() and len(values) < 18:
            values.append(self.number("triangle coordinate"))
        if len(values) == 9:
            return Mesh(np.array(values).reshape(3, 3), np.array([[0, 1, 2]]), name="triangle")
        if len(values) == 18:
            data = np.array(values).reshape(3, 2, 3)
            return Mesh(data[:, 0], np.array([[0, 1, 2]]), data[:, 1], name="triangle")
        raise ParseError(token, f"triangle needs 9 numbers (V1 V2 V3) or 18 (V1 N1 V2 N2 V3 "
                                f"N3), got {len(values)}")

    def triangle_uv(self, token: Token) -> Mesh:
        """triangleuv: each corner's position, normal and (u, v), which map uv blends."""
        values = []
        while self.at_number() and len(values) < 24:
            values.append(self.number("triangleuv coordinate"))
        if len(values) != 24:
            raise ParseError(token, f"triangleuv needs 24 numbers (V1 N1 UV1 V2 N2 UV2 V3 N3 "
                                    f"UV3), got {len(values)}")
        corners = np.array(values).reshape(3, 8)
        return Mesh(corners[:, :3], np.array([[0, 1, 2]]), corners[:, 3:6],
                    name="triangleuv", uvs=corners[:, 6:])

    def mesh_file(self) -> Mesh:
        token = self.next("a mesh file name")
        name = token.text[1:-1] if token.kind == "string" else token.text
        path = os.path.join(os.path.dirname(token.file), name)
        try:
            return load_mesh_file(path)
        except InputError as error:
            raise ParseError(token, str(error)) from None

    def height_field_file(self) -> Mesh:
        """`heightfield FILE`: Rayshade's binary height field (hf.c), relative to the scene
        file: its size N as a native int, then N rows of N native floats, row y's heights
        from x = 0."""
        token = self.next("a height field file name")
        name = token.text[1:-1] if token.kind == "string" else token.text
        path = os.path.join(os.path.dirname(token.file), name)
        try:
            with open(path, "rb") as stream:
                data = stream.read()
        except OSError as error:
            raise ParseError(token, f"cannot read height field {name!r} "
                                    f"({error.strerror})") from None
        size = int(np.frombuffer(data[:4], np.int32)[0]) if len(data) >= 4 else 0
        if not 2 <= size <= MAX_HEIGHT_FIELD:
            raise ParseError(token, f"height field {name!r}: its size must be 2 to "
                                    f"{MAX_HEIGHT_FIELD}, got {size}")
        if len(data) < 4 + 4 * size * size:
            raise ParseError(token, f"height field {name!r}: {size} x {size} heights need "
                                    f"{4 + 4 * size * size} bytes, the file has {len(data)}")
        heights = np.frombuffer(data, np.float32, size * size, 4).reshape(size, size)
        if not np.all(np.isfinite(heights)):
            raise ParseError(token, f"height field {name!r}: heights must be finite")
        try:
            return primitives.height_field(heights)
        except InputError as error:
            raise ParseError(token, f"height field {name!r}: {error}") from None

    def triangle_list(self, start: Token) -> Mesh:
        """The notes' inline list: v X Y Z, n X Y Z (the normal of the vertex before it),
        t I J K (0-based), and (as scene_text writes a primitive's triangles) shape KIND
        PARAMETER and the 3 x 4 transform that places it, closed by end."""
        vertices: list[np.ndarray] = []
        normals: dict[int, np.ndarray] = {}
        faces: list[list[int]] = []
        shape = None
        while True:
            token = self.next("v, n, t, shape or end")
            if token.text == "end":
                break
            if token.text == "shape":
                shape = self.shape_line()
                continue
            if token.text == "v":
                vertices.append(self.vector("vertex"))
            elif token.text == "n":
                if not vertices:
                    raise ParseError(token, "a normal must follow its vertex")
                normals[len(vertices) - 1] = self.vector("normal")
            elif token.text == "t":
                indices = []
                for _ in range(3):
                    index_token = self.peek()
                    value = self.number("vertex index")
                    if value != int(value) or not 0 <= value < len(vertices):
                        raise ParseError(index_token, f"vertex index {value:g} out of range "
                                                      f"0..{len(vertices) - 1}")
                    indices.append(int(value))
                faces.append(indices)
            else:
                raise ParseError(token, f"expected v, n, t, shape or end, got {token.text!r}")
        if not faces:
            raise ParseError(start, "triangles block has no triangles")
        vertex_array = np.array(vertices)
        normal_array = None
        if len(normals) == len(vertices):
            normal_array = np.array([normals[i] for i in range(len(vertices))])
        elif normals:
            self.warn_once("partial-normals", start, "some vertices have no normal: all normals "
                                                     "are averaged from the faces instead")
        try:
            return Mesh(vertex_array, np.array(faces), normal_array, name="triangles",
                        shape=shape)
        except InputError as error:
            raise ParseError(start, str(error)) from None

    def shape_line(self) -> shapes.Shape:
        kind = self.word("a shape's kind")
        if kind.text not in shapes.SHAPE_KINDS:
            raise ParseError(kind, f"unknown shape {kind.text!r}; choose one of "
                                   f"{', '.join(shapes.SHAPE_KINDS)}")
        parameter = self.number("shape parameter")
        matrix = np.eye(4)
        matrix[:3] = np.array(self.numbers(12, "shape transform value")).reshape(3, 4)
        if abs(np.linalg.det(matrix[:3, :3])) < 1e-300:
            raise ParseError(kind, "shape transform is singular")
        return shapes.Shape(kind.text, matrix, parameter)

    def container(self, token: Token, surface: Material | None) -> list[Part]:
        """A list, grid or CSG block: objects, and (as in Rayshade's grammar) surface
        definitions, applysurf and named objects, whose applysurf holds to the block's end.
        Its parts with no surface take the block's, or the surface current after it."""
        if token.text == "grid":
            self.numbers(3, "grid size")
        if token.text in ("intersect", "difference") and self.state.csg_token is None:
            self.state.csg_token = token
        outer, self.state.parts = self.state.parts, []
        self.state.current_surfaces.append(None)
        operands: list[list[Part]] = []   # each statement's objects
        while True:
            inner = self.peek()
            if inner is None:
                raise ParseError(token, f"'{token.text}' block has no matching 'end'")
            if inner.text == "end":
                self.position += 1
                break
            if inner.text not in PRIMITIVES and inner.text not in BLOCK_STATEMENTS:
                raise ParseError(inner, f"expected an object or 'end', got {inner.text!r}")
            before = len(self.state.parts)
            self.statement()  # objects are added to state.parts
            if len(self.state.parts) > before:
                operands.append(self.state.parts[before:])
        self.state.current_surfaces.pop()
        parts, self.state.parts = self.state.parts, outer
        if token.text in CSG_OPERATIONS:
            parts = self.solid(token, operands)
        surface = surface or self.state.current_surfaces[-1]
        return [part.with_surface(surface) for part in parts]

    def solid(self, token: Token, operands: list[list[Part]]) -> list[Part]:
        """A CSG block's objects, made the leaves of one solid: each statement in it one
        operand (an object, a solid of its own, or a list of objects: one operand whose
        hits go in or out by their own normals, as Rayshade's list does)."""
        if len(operands) < 2:
            if not operands:
                return []
            raise ParseError(token, f"CSG '{token.text}' needs at least two objects")
        parts: list[Part] = []
        shapes: list[CsgOperand] = []
        for operand in operands:
            plain: list[int] = []
            inner: dict[FileSolid, dict[int, int]] = {}   # an inner solid's leaves, renumbered
            for part in operand:
                if part.solid is None:
                    plain.append(len(parts))
                else:
                    inner.setdefault(part.solid, {})[part.leaf] = len(parts)
                parts.append(part)
            pieces: list[CsgOperand] = [solid.shape.renumbered(mapping)
                                        for solid, mapping in inner.items()]
            if plain:
                pieces.insert(0, plain[0] if len(plain) == 1 else tuple(plain))
            # (a list that holds solids: the union of its objects and its solids)
            shapes.append(pieces[0] if len(pieces) == 1 else Csg("union", tuple(pieces)))
        shape = Csg(token.text, tuple(shapes))  # type: ignore[arg-type]
        if (operations := shape.merged().operation_count()) > MAX_CSG_OPERATIONS:
            raise ParseError(token, f"CSG '{token.text}' of {operations} operations (nested "
                                    f"ones of one kind merged); at most "
                                    f"{MAX_CSG_OPERATIONS} are supported")
        solid = FileSolid(shape)
        return [replace(part, solid=solid, leaf=leaf) for leaf, part in enumerate(parts)]

    def transforms(self, parts: list[Part]) -> list[Part]:
        """The transforms written after an object, applied to it, then its textures. As in
        Rayshade's grammar (Object Transforms Texture*), the transforms written after a
        `texture` belong to that texture."""
        matrix = np.eye(4)
        while (token := self.peek()) is not None and token.text in TRANSFORMS:
            self.position += 1
            matrix = self.transform_step(token) @ matrix
        textures: list[SolidTexture] = []
        while (token := self.peek()) is not None and token.text == "texture":
            self.position += 1
            texture = self.texture(token)
            if texture is not None:
                # (cloud's ray, as Rayshade's TextRayToPrim: back through the object's own
                # transforms into its primitive's space)
                ray_space = texture.to_ray @ np.linalg.inv(matrix)
                textures.append(replace(texture, to_ray=ray_space))
        moved = parts if np.array_equal(matrix, np.eye(4)) else [
            moved_part(part, matrix) for part in parts]
        if textures:
            moved = [replace(part, textures=part.textures + tuple(textures)) for part in moved]
        return moved

    def transform_step(self, token: Token) -> np.ndarray:
        """One transform's matrix (4 x 4)."""
        step = np.eye(4)
        if token.text == "translate":
            step[:3, 3] = self.vector("translation")
        elif token.text == "scale":
            factors = self.vector("scale factors")
            if np.any(np.abs(factors) < DEGENERATE_SCALE):
                raise ParseError(token, f"degenerate scale {' '.join(f'{f:g}' for f in factors)}: "
                                        f"each factor must be at least {DEGENERATE_SCALE:g} in "
                                        f"size (as Rayshade's)")
            step[:3, :3] = np.diag(factors)
        elif token.text == "rotate":
            axis = self.vector("rotation axis")
            angle = math.radians(self.number("rotation angle"))
            if np.linalg.norm(axis) == 0:
                raise ParseError(token, "rotation axis must not be zero")
            step[:3, :3] = rotation(axis / np.linalg.norm(axis), angle)
        else:  # transform
            values = self.numbers(9, "transform value")
            step[:3, :3] = np.array(values).reshape(3, 3).T  # Rayshade: row vectors
            if self.at_number():
                step[:3, 3] = self.vector("transform translation")
            if abs(np.linalg.det(step[:3, :3])) < 1e-12:
                raise ParseError(token, "transform matrix is singular")
        return step

    def texture(self, start: Token) -> SolidTexture | None:
        """`texture NAME ARGS... [TRANSFORMS]`: a solid texture in the space of the object it
        follows (None for the textures that are parsed and not drawn, with a warning)."""
        name = self.word("a texture name")
        if name.text in UNDRAWN_TEXTURES:
            self.warn_once(f"texture {name.text}", name,
                           f"texture '{name.text}' is not drawn ({UNDRAWN_TEXTURES[name.text]})")
            self.skip_texture_arguments()
            while (token := self.peek()) is not None and token.text in TRANSFORMS:
                self.position += 1
                self.transform_step(token)
            return None
        if name.text not in TEXTURE_KINDS:
            raise ParseError(name, f"unknown texture {name.text!r}; choose one of "
                                   f"{', '.join(TEXTURE_KINDS + tuple(UNDRAWN_TEXTURES))}")
        image = None
        if name.text in ("sky", "cloud") and self.state.see_through_texture is None:
            self.state.see_through_texture = name
        if name.text == "image":
            image, values, surface, mapping = self.image_options()
            colormap = None
        else:
            # (checker, stripe: Surface first; blotch: Expr Surface; mount: Filename Expr Expr)
            surface = (self.surface_spec(required=True) if name.text in ("checker", "stripe")
                       else None)
            colormap = None
            if name.text in COLORMAP_KINDS:
                colormap = read_colormap(self.next(f"{name.text}'s colour map file"))
            values = [self.number(f"{name.text} {value}") for value in TEXTURE_VALUES[name.text]]
            if name.text == "blotch":
                surface = self.surface_spec(required=True)
            mapping = self.mapping() if name.text == "stripe" else None
        if name.text in ("marble", "fbm") and (token := self.peek()) is not None and (
                token.kind == "string" or (token.kind == "word"
                                           and token.text not in STATEMENT_WORDS)):
            self.position += 1
            colormap = read_colormap(token)
        matrix = np.eye(4)
        while (token := self.peek()) is not None and token.text in TRANSFORMS:
            self.position += 1
            matrix = self.transform_step(token) @ matrix
        try:
            return SolidTexture(name.text, np.linalg.inv(matrix), tuple(values), surface,
                                colormap, mapping, np.linalg.inv(matrix), to_ray=matrix,
                                image=image)
        except InputError as error:
            raise ParseError(name, str(error)) from None

    def image_options(self) -> tuple[TextureImage, list[float], Material | None,
                                     Mapping | None]:
        """`image FILE` and its options in any order (Rayshade's ImageTextOption): component
        NAME, tile U V, textsurf SURFACE, range HI LO, smooth, map ...; the texture's
        values (TEXTURE_VALUES' order), textsurf and mapping."""
        image = self.image_file(self.next("an image file name"))
        values = {"component": 0.0, "hi": 1.0, "lo": 0.0, "smooth": 0.0, "tileu": 0.0,
                  "tilev": 0.0}
        surface = mapping = None
        while (token := self.peek()) is not None:
            if token.text == "component":
                self.position += 1
                word = self.word("a surface component (" + ", ".join(IMAGE_COMPONENTS[1:]) + ")")
                component = SURFACE_SYNONYMS.get(word.text, word.text)
                if component not in IMAGE_COMPONENTS[1:]:
                    raise ParseError(word, f"unknown image component {word.text!r}; choose one "
                                           f"of {', '.join(IMAGE_COMPONENTS[1:])}")
                if component in ONE_CHANNEL_COMPONENTS and image.channels != 1:
                    raise ParseError(word, f"image {image.name!r} must have 1 channel for "
                                           f"component {component} (it has {image.channels})")
                values["component"] = float(IMAGE_COMPONENTS.index(component))
            elif token.text == "tile":
                self.position += 1
                values["tileu"], values["tilev"] = (self.number("image tile u"),
                                                    self.number("image tile v"))
            elif token.text == "textsurf":
                self.position += 1
                surface = self.surface_spec(required=True)
            elif token.text == "range":
                self.position += 1
                values["hi"], values["lo"] = (self.number("image range high"),
                                              self.number("image range low"))
            elif token.text == "smooth":
                self.position += 1
                values["smooth"] = 1.0
            elif token.text == "map":
                mapping = self.mapping()
            else:
                break
        return image, [values[name] for name in TEXTURE_VALUES["image"]], surface, mapping

    def image_file(self, token: Token) -> TextureImage:
        """The image a texture names (relative to the scene file), read once however many
        textures name it (image.c's ImageFind)."""
        name = token.text[1:-1] if token.kind == "string" else token.text
        path = os.path.normpath(os.path.join(os.path.dirname(token.file), name))
        if path not in self.state.images:
            try:
                self.state.images[path] = read_texture_image(path, name)
            except InputError as error:
                raise ParseError(token, str(error)) from None
        return self.state.images[path]

    def mapping(self) -> Mapping | None:
        """An optional `map uv | spherical | cylindrical | planar`, the last three with an
        optional centre, up (planar: v axis) and u axis (None where none is written)."""
        if (token := self.peek()) is None or token.text != "map":
            return None
        self.position += 1
        kind = self.word("a mapping (" + ", ".join(MAPPINGS) + ")")
        if kind.text not in MAPPINGS:
            raise ParseError(kind, f"unknown mapping {kind.text!r}; choose one of "
                                   f"{', '.join(MAPPINGS)}")
        if kind.text == "uv" or not self.at_number():
            return Mapping(kind.text)
        centre = self.vector(f"{kind.text} mapping centre")
        up = self.vector(f"{kind.text} mapping {'v axis' if kind.text == 'planar' else 'up'}")
        uaxis = self.vector(f"{kind.text} mapping u axis")
        try:
            return Mapping(kind.text, tuple(centre), tuple(up), tuple(uaxis))
        except InputError as error:
            raise ParseError(kind, str(error)) from None


def moved_part(part: Part, matrix: np.ndarray) -> Part:
    """A part moved by `matrix` (4 x 4), its textures with it."""
    textures = tuple(texture.moved(matrix) for texture in part.textures)
    if part.plane is not None:
        point, normal = part.plane
        return replace(part, textures=textures, plane=(
            matrix[:3, :3] @ point + matrix[:3, 3], np.linalg.inv(matrix[:3, :3]).T @ normal))
    assert part.mesh is not None
    return replace(part, textures=textures, mesh=transformed(part.mesh, matrix))


def read_colormap(token: Token) -> np.ndarray:
    """A colour map file (textaux.c's ColormapRead): up to 256 lines of R G B, 0 to 255,
    relative to the scene file; the entries it leaves out are black."""
    name = token.text[1:-1] if token.kind == "string" else token.text
    path = os.path.join(os.path.dirname(token.file), name)
    colours = np.zeros((256, 3))
    try:
        with open(path, encoding="utf-8", errors="replace") as stream:
            lines = stream.readlines()
    except OSError as error:
        raise ParseError(token, f"cannot read colour map {name!r} ({error.strerror})") from None
    for number, line in enumerate(lines[:256]):
        try:
            colours[number] = [int(word) for word in line.split()[:3]]
            if len(line.split()) < 3:
                raise ValueError
        except ValueError:
            raise ParseError(token, f"colour map {name!r}, line {number + 1}: expected three "
                                    f"whole numbers R G B") from None
    return colours / 255.0


def placed_anew(parts: list[Part]) -> list[Part]:
    """A named object's parts placed once more: each CSG solid among them a solid of its own."""
    fresh: dict[FileSolid, FileSolid] = {}
    return [part if part.solid is None else
            replace(part, solid=fresh.setdefault(part.solid, FileSolid(part.solid.shape)))
            for part in parts]


def rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    return np.array([
        [c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
        [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
        [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)],
    ])
