"""The ways a raster mode is drawn (techniques): the WGSL entry module, vertices and lighting
stage of each."""

from __future__ import annotations

from dataclasses import dataclass

from wgshade.gpu.layout import COLOUR_FORMAT, MAX_DEFERRED_OBJECTS, SURFACE_FORMAT
from wgshade.scene.errors import InputError

# The output pass's entry module and its source: the colour target or deferred lighting.
COLOUR_OUTPUT = ("normalise", "colour_target")
DEFERRED_OUTPUT = ("normalise", "deferred_lighting")


@dataclass(frozen=True)
class Technique:
    """How a shading mode draws, for one interpolation: decided once, by `technique()`.

    `vertices` says what the draw reads: "indexed" (positions and vertex normals through the
    index buffer), "provoking" (flat mode's own provoking vertices, indexed), "pulled" (each
    corner read from storage by its vertex index, with the polygon corners bound for screen-
    space and scan-line weights) or "edges" (the wire frame: each face's own edges, pulled,
    then bands for the boundaries and silhouettes).
    `lit` says where the model is evaluated: per "vertex", per "fragment", in the "output"
    pass (deferred, once a pixel), or "none".
    """

    name: str
    modules: tuple[str, ...]
    vertices: str
    lit: str
    whole_polygons: bool = False   # pulled: scan-line interpolation over whole quads
    varyings: str = "LitVertex"    # the struct its vertex stage hands its shade()

    @property
    def deferred(self) -> bool:
        return self.lit == "output"

    @property
    def target_format(self) -> str:
        return SURFACE_FORMAT if self.deferred else COLOUR_FORMAT


WIREFRAME = Technique("wireframe", ("wireframe",), "edges", "none")
FLAT = Technique("flat", ("flat",), "provoking", "vertex")
GOURAUD = Technique("gouraud", ("gouraud",), "indexed",
                    "vertex")
DEFERRED_PHONG = Technique("phong deferred",
                           ("phong_deferred",),
                           "indexed", "output", varyings="SurfaceVertex")
FORWARD_PHONG = Technique("phong forward",
                          ("phong_forward",),
                          "indexed", "fragment", varyings="PhongVertex")
SCANLINE_GOURAUD = ("scanline_gouraud",)
SCANLINE_PHONG = ("scanline_phong",)
TECHNIQUES = (WIREFRAME, FLAT, GOURAUD, DEFERRED_PHONG, FORWARD_PHONG,
              Technique("gouraud screen", SCANLINE_GOURAUD, "pulled", "vertex",
                        varyings="ScanVertex"),
              Technique("gouraud scanline", SCANLINE_GOURAUD, "pulled", "vertex", True,
                        "ScanVertex"),
              Technique("phong screen", SCANLINE_PHONG, "pulled", "fragment",
                        varyings="ScanVertex"),
              Technique("phong scanline", SCANLINE_PHONG, "pulled", "fragment", True,
                        "ScanVertex"))


def technique(mode: str, interpolation: str, object_count: int,
              coloured: bool = False) -> Technique:
    """How `mode` draws with `interpolation`, for a scene of `object_count` objects, with
    vertex colours or textures or (`coloured` False) without.

    The wire frame and constant shading interpolate nothing, so interpolation leaves them as
    they are. Screen-space and scan-line interpolation take their weights from each polygon's
    projected corners. Perspective Phong (and the trace mode, whose rays start from its
    surface) is lit once a pixel in the output pass, unless the
    scene has more objects than the output pass's uniform array of materials holds, or vertex
    colours or textures, which the deferred surface target has no room for."""
    if mode == "wireframe":
        return WIREFRAME
    if mode == "flat":
        return FLAT
    if mode == "trace":   # deferred Phong's surface, then rays from each pixel's point
        # (radiosity's vertex colours are read by the rays, and come here as not `coloured`)
        if object_count > MAX_DEFERRED_OBJECTS or coloured:
            raise InputError(f"trace mode draws up to {MAX_DEFERRED_OBJECTS} objects without "
                             "vertex colours or textures")
        return DEFERRED_PHONG
    if interpolation in ("screen", "scanline"):
        return next(t for t in TECHNIQUES if t.name == f"{mode} {interpolation}")
    if mode == "gouraud":
        return GOURAUD
    return DEFERRED_PHONG if object_count <= MAX_DEFERRED_OBJECTS and not coloured \
        else FORWARD_PHONG
