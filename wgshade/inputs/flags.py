"""The command line's flags: one parser for `wgshade`, read also by batches and the explorer."""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar

if TYPE_CHECKING:
    pass
from wgshade.geometry.framing import AXES, VIEWS
from wgshade.scene.camera import PROJECTIONS
from wgshade.scene.errors import InputError
from wgshade.scene.materials import BRASS
from wgshade.scene.options import (
    FRESNEL_MODELS,
    ILLUMINATION_MODELS,
    INTERPOLATIONS,
    NORMALISE_MODES,
    POWER_MODELS,
    SHADING_MODES,
    SPECULAR_MODELS,
)

T = TypeVar("T")

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2
CREASE_UNSET = object()  # --crease not given: each input's own default
MATERIAL_PRESETS = tuple(BRASS)


def _size(text: str) -> tuple[int, int]:
    try:
        width, height = (int(part) for part in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must look like 512x512, got {text!r}") from None
    if width < 1 or height < 1:
        raise argparse.ArgumentTypeError(f"size must be at least 1x1, got {text!r}")
    return width, height


def _tessellation(text: str) -> tuple[int, int]:
    try:
        subdivisions, segments = (int(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected S,N such as 4,64, got {text!r}") from None
    if not (0 <= subdivisions <= 8 and 3 <= segments <= 4096):
        raise argparse.ArgumentTypeError("S must be 0..8 and N 3..4096")
    return subdivisions, segments


def _triple(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}") from None
    return x, y, z


def _pn_level(text: str) -> int:
    from wgshade.geometry.refine import MAX_PN_LEVEL

    try:
        level = int(text)
    except ValueError:
        level = 0
    if not 1 <= level <= MAX_PN_LEVEL:
        raise argparse.ArgumentTypeError(f"PN triangle segments must be a whole number 1 to "
                                         f"{MAX_PN_LEVEL}, got {text}")
    return level


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 <= value <= 0.5:
        raise argparse.ArgumentTypeError(f"tolerance must be a fraction 0 to 0.5 of the "
                                         f"mesh's size, got {text}")
    return value


def _crease(text: str) -> float | None:
    if text.lower() == "none":
        return None
    try:
        angle = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an angle in degrees or none, got {text!r}"
                                         ) from None
    if not 0.0 <= angle <= 180.0:
        raise argparse.ArgumentTypeError(f"crease angle must be 0 to 180 degrees, got {text}")
    return angle


def _modes(text: str) -> list[str]:
    """Shading modes, given apart (--modes flat phong) or with commas (--modes flat,phong)."""
    modes = [mode for mode in text.split(",") if mode]
    for mode in modes:
        if mode not in SHADING_MODES:
            raise argparse.ArgumentTypeError(f"unknown mode {mode!r}; choose from "
                                             f"{', '.join(SHADING_MODES)}")
    return modes


def _add_shading_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mode", choices=SHADING_MODES, help="shading mode (default phong)")
    parser.add_argument("--specular", choices=SPECULAR_MODELS,
                        help="(R.V)^n or (N.H)^n (default phong)")
    parser.add_argument("--power", choices=POWER_MODELS,
                        help="cos^n, the notes' cos/(n - n cos + cos), or cos^n from a look-up "
                             "table (default exact)")
    parser.add_argument("--model", choices=ILLUMINATION_MODELS,
                        help="the notes' empirical model, or the physical one: Cook-Torrance "
                             "microfacets with Fresnel (default empirical)")
    parser.add_argument("--fresnel", choices=FRESNEL_MODELS,
                        help="physical model: the exact Fresnel equation or Schlick's "
                             "approximation (default exact)")
    parser.add_argument("--viewer", choices=("local", "infinite"),
                        help="V per point, or one V for a viewer at infinity (default local)")
    parser.add_argument("--interpolation", choices=INTERPOLATIONS,
                        help="perspective-correct or screen-space interpolation (default "
                             "perspective)")
    parser.add_argument("--normalise", choices=NORMALISE_MODES,
                        help="keeping several lights in range: clip each channel, clamp each "
                             "light at 1/m, divide a pixel by its largest channel, the "
                             "picture by its largest value, or (animate) every frame by the "
                             "largest value of the whole sequence; for one picture sequence "
                             "is frame (default saturate)")
    parser.add_argument("--gamma", type=float, help="output gamma (default 1: none)")
    parser.add_argument("--all-edges", action="store_true", default=None,
                        help="wire frame: show hidden edges too")
    parser.add_argument("--line-width", type=float, metavar="PX",
                        help="wire frame: line width in pixels (default 1.5)")
    parser.add_argument("--wire-colour", "--wire-color", type=_triple, metavar="R,G,B",
                        dest="wire_colour", help="wire frame: line colour (default 1,1,1)")
    parser.add_argument("--size", type=_size, metavar="WxH", help="image size")
    parser.add_argument("--samples", type=int, metavar="N",
                        help="N x N jittered samples a pixel, averaged (default 1)")
    parser.add_argument("--material", choices=MATERIAL_PRESETS,
                        help="give every object this one of the notes' brass surfaces")
    parser.add_argument("--specpow", type=float, metavar="N",
                        help="every object's specular power n (after --material)")
    parser.add_argument("--maxdepth", type=int, metavar="N",
                        help="trace mode: reflected and refracted rays at most N deep "
                             "(default 5, or the file's maxdepth)")
    parser.add_argument("--radiosity", action=argparse.BooleanOptionalAction, default=None,
                        help="solve the diffuse interreflection (colour bleeding) and draw "
                             "it in place of the ambient term (default: the file's "
                             "radiosity statement, else off)")
    parser.add_argument("--patch-size", type=float, metavar="S",
                        help="radiosity: patches of about S a side, in scene units "
                             "(default 1/12 of the scene's diagonal)")
    parser.add_argument("--residual", type=float, metavar="R",
                        help="radiosity: solve until the unshot energy is under R of what "
                             "the emitters and lights put in (default 0.001)")
    parser.add_argument("--elements", type=int, metavar="N",
                        help="radiosity: cut every patch into N x N elements, N 1, 2 or 4 "
                             "(default 2 x 2, and 4 x 4 where the solution bends)")


def _add_input(parser: argparse.ArgumentParser,
               output_help: str = "picture to write (.png, .jpg, ...)",
               output_required: bool = True) -> None:
    parser.add_argument("input", help="a Rayshade scene file (.ray), or a mesh file (OBJ, PLY, "
                                      "STL, GLB, ... through trimesh)")
    parser.add_argument("-o", "--output", required=output_required, help=output_help)
    parser.add_argument("--tessellation", type=_tessellation, metavar="S,N",
                        help="scene files: sphere subdivisions S and N segments around "
                             "cylinders, cones, discs and tori (default 4,64)")
    parser.add_argument("--crease", type=_crease, metavar="DEG", default=CREASE_UNSET,
                        help="faces meeting at a sharper angle do not share averaged normals "
                             "(none: averaged across every edge; default 60 for mesh files "
                             "without normals, the file's crease statement or none for scene "
                             "files)")
    parser.add_argument("--pn-triangles", type=_pn_level, metavar="N",
                        help="every face a curved PN triangle cut N segments an edge, whose "
                             "outline follows its normals (the notes' silhouette problem)")
    parser.add_argument("--split-t-junctions", type=_fraction, nargs="?", const=1e-6,
                        metavar="TOL", help="split faces at the vertices on their open edges, "
                        "snapping those within TOL of the mesh's size (default 1e-6) onto "
                        "them (the notes' shared-vertex problem)")
    parser.add_argument("--up", choices=tuple(AXES), help="mesh files: the model's up axis "
                                                           "(default y)")
    parser.add_argument("--view", choices=tuple(VIEWS),
                        help="mesh files: where the framing camera stands (default "
                             "three-quarter: front, a little right and above)")
    parser.add_argument("--eye", type=_triple, metavar="X,Y,Z", help="camera eye point")
    parser.add_argument("--look", type=_triple, metavar="X,Y,Z", help="camera look point")
    parser.add_argument("--fov", type=float, metavar="DEG",
                        help="field of view: mesh files, of the picture's narrower side "
                             "(default 40); scene files, Rayshade's horizontal fov")
    parser.add_argument("--projection", choices=PROJECTIONS,
                        help="perspective (a pinhole; the default) or orthographic (parallel "
                             "rays along the view direction)")
    parser.add_argument("--view-height", type=float, metavar="H",
                        help="orthographic: the picture's height in scene units (default: "
                             "fitted to a mesh file; for scene files what the fov spans at "
                             "the look point)")
    parser.add_argument("--camera", metavar="FILE.json",
                        help="a calibrated pinhole camera: intrinsics fx, fy, cx, cy (pixels, "
                             "OpenCV's convention), width, height and a 4x4 camera_to_world "
                             "or world_to_camera pose, convention opencv or opengl")
    _add_shading_options(parser)


def _add_orbit(parser: argparse.ArgumentParser) -> None:
    moving = parser.add_mutually_exclusive_group()
    moving.add_argument("--orbit-light", action="store_true",
                        help="carry the first light round the scene (the default)")
    moving.add_argument("--orbit-eye", action="store_true", help="carry the eye round instead")


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line, exit code 2, like every other bad input."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"wgshade: error: {message} (see wgshade --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="wgshade",
        description="Headless renderer of the classic illumination and shading models "
                    "(wire frame, constant, Gouraud, Phong) on CPU Vulkan.")
    parser.add_argument("--version", action="version",
                        version=f"wgshade {_version()}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    render = commands.add_parser("render", help="render a scene or mesh file to a picture")
    _add_input(render, output_required=False)
    render.add_argument("--depth", metavar="FILE",
                        help="also write the depth along the view axis: .npy or .exr "
                             "(float32, inf for background) or a 16-bit .png "
                             "(depth x --depth-scale, 0 for background)")
    render.add_argument("--depth-scale", type=float, metavar="S", default=None,
                        help="16-bit depth PNG: levels per scene unit (default 1000)")
    render.add_argument("--normals", metavar="FILE",
                        help="also write the shaded unit normals: .npy or .exr (float32), or "
                             "an 8-bit .png of (n + 1) / 2")
    render.add_argument("--ids", metavar="FILE",
                        help="also write object and face indices: .npy ((H, W, 2) int32, -1 "
                             "for background), or a 16-bit .png of object index + 1")
    render.add_argument("--positions", metavar="FILE",
                        help="also write world-space points: .npy (float64) or .exr, NaN for "
                             "background")
    render.add_argument("--frames", type=int, metavar="N",
                        help="with --frame: the picture is one frame of `wgshade animate`'s N")
    render.add_argument("--frame", type=int, metavar="I",
                        help="which frame of --frames N, from 0 (default 0); with --normalise "
                             "sequence divided by the peak of all N")
    _add_orbit(render)

    compare = commands.add_parser("compare", help="a labelled sheet of the scene in each "
                                                  "shading mode, or each variant")
    _add_input(compare)
    compare.add_argument("--modes", nargs="+", type=_modes, metavar="MODE",
                         help="shading modes to show (default all four)")
    compare.add_argument("--vary", choices=("specular", "power", "normalise", "interpolation"),
                         help="show each value of this instead of each mode")

    animate = commands.add_parser("animate", help="an animation with the light or the eye "
                                                  "moving round the scene")
    _add_input(animate, "animation to write (.gif, or .mp4 with wgshade[video])")
    animate.add_argument("--frames", type=int, default=24, help="number of frames (default 24)")
    _add_orbit(animate)
    animate.add_argument("--fps", type=float, default=12.0, help="frames a second (default 12)")
    animate.add_argument("--quiet", action="store_true", help="no progress bar")

    profile = commands.add_parser("profile", help="intensity along one scan line, per mode "
                                                  "(the notes' Mach-band figure)")
    _add_input(profile, "plot to write (.png, .svg, .pdf; needs wgshade[plots])")
    profile.add_argument("--row", type=int, required=True, help="image row, 0 at the top")
    profile.add_argument("--modes", nargs="+", type=_modes, metavar="MODE",
                         help="modes to plot (default flat gouraud phong)")
    profile.add_argument("--csv", help="also write the numbers to this .csv file")

    curves = commands.add_parser("curves", help="cos^n beside the notes' cheap stand-in")
    curves.add_argument("-o", "--output", required=True, help="plot to write (.png, .svg, .pdf)")

    demo = commands.add_parser("demo", help="render the notes' figures into a folder")
    demo.add_argument("folder", nargs="?", default="wgshade-demo",
                      help="where to write (default ./wgshade-demo)")

    batch = commands.add_parser("batch", help="render a manifest's jobs (scenes x options x "
                                              "frames) on worker processes or a Dask cluster")
    batch.add_argument("manifest", help="jobs: a .toml or .json manifest (docs/batches.md)")
    batch.add_argument("-o", "--output", required=True, metavar="FOLDER",
                       help="folder for the pictures and results.json")
    batch.add_argument("--workers", type=int, metavar="N",
                       help="worker processes, each with its own device (default: the cores)")
    batch.add_argument("--cluster", metavar="ADDRESS",
                       help="a Dask scheduler (tcp://host:8786) to send the jobs to instead; "
                            "needs wgshade[cluster]")
    batch.add_argument("--quiet", action="store_true", help="no progress bar")

    check = commands.add_parser("check", help="compare pictures with approved (golden) ones, "
                                              "with an HTML report of the failures")
    check.add_argument("golden", metavar="GOLDEN_DIR", help="the approved pictures")
    check.add_argument("pictures", metavar="PICTURES_DIR",
                       help="the new pictures (a batch's folder), matched by relative path")
    check.add_argument("--max-diff", type=int, default=0, metavar="L",
                       help="a pixel differs when a channel is more than L levels off "
                            "(default 0)")
    check.add_argument("--max-fraction", type=float, default=0.0, metavar="F",
                       help="a picture fails when more than F of its pixels differ "
                            "(default 0)")
    check.add_argument("--min-ssim", type=float, metavar="S",
                       help="and when its structural similarity is below S (0..1)")
    check.add_argument("--report", metavar="FILE.html",
                       help="where to write the report (default PICTURES_DIR/report.html)")
    from wgshade.batch.golden import UpdateFlag

    check.add_argument("--update", action=UpdateFlag,
                       help="approve the new pictures that fail: copy them into GOLDEN_DIR")
    check.add_argument("--prune", action=UpdateFlag, dest="update",
                       help="with --update: remove the approved pictures that have no new one")

    serve = commands.add_parser("serve", help="a live explorer of a scene or mesh in the "
                                              "browser (a local web page)")
    serve.add_argument("input", nargs="?", help="a scene or mesh file (default: the notes' "
                                                "four-modes sphere)")
    serve.add_argument("--host", default="127.0.0.1",
                       help="address to listen on (default 127.0.0.1: this machine only)")
    serve.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    serve.add_argument("--size", type=_size, metavar="WxH", help="picture size")

    commands.add_parser("info", help="print the Vulkan adapter, driver and package versions")
    return parser


def _version() -> str:
    from wgshade.version import __version__

    return __version__


def render_flags() -> dict[str, argparse.Action]:
    """`wgshade render`'s flags by their dest (a batch's job keys)."""
    parser = build_parser()
    commands = next(action for action in parser._actions
                    if isinstance(action, argparse._SubParsersAction))
    render = commands.choices["render"]
    return {action.dest: action for action in render._actions if action.option_strings}


@functools.lru_cache(maxsize=1)
def _parser() -> Any:
    return build_parser()


def parse_render(argv: Sequence[str], where: str = "") -> Any:
    """`wgshade render ARGV -o -`'s arguments, errors raised as InputError."""
    stderr = io.StringIO()
    try:
        with contextlib.redirect_stderr(stderr):
            return _parser().parse_args(["render", *argv, "-o", "-"])
    except SystemExit:
        message = stderr.getvalue().strip().splitlines()
        text = message[-1] if message else "bad flags"
        text = text.removeprefix("wgshade: error: ").removesuffix(" (see wgshade --help)")
        raise InputError(f"{where}: {text}" if where else text) from None
