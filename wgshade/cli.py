"""The `wgshade` command. Each subcommand imports only what it needs, so --help stays fast."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, NoReturn, TypeVar

if TYPE_CHECKING:
    from wgshade.inputs import InputCache
    from wgshade.renderer import Renderer
    from wgshade.scene import Camera, Object, RenderOptions, Scene

T = TypeVar("T")

from wgshade.framing import AXES, VIEWS
from wgshade.materials import BRASS
from wgshade.scene import (FRESNEL_MODELS, ILLUMINATION_MODELS, INTERPOLATIONS,
                           NORMALISE_MODES, POWER_MODELS, PROJECTIONS, SHADING_MODES,
                           SPECULAR_MODELS)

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
    from wgshade.refine import MAX_PN_LEVEL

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


def _chosen_options(args: argparse.Namespace, base: RenderOptions) -> RenderOptions:
    from dataclasses import replace

    chosen = {name: getattr(args, name) for name in
              ("mode", "specular", "power", "model", "fresnel", "viewer", "interpolation",
               "normalise", "gamma",
               "all_edges", "line_width", "wire_colour", "samples", "maxdepth",
               "radiosity", "patch_size", "residual", "elements")
              if getattr(args, name, None) is not None}
    return replace(base, **chosen)


def _warn_of_idle_flags(args: argparse.Namespace, options: RenderOptions,
                        scene_file: bool) -> None:
    """A flag that does nothing for this input or mode says so, rather than pass silently."""
    idle = []
    if options.mode != "wireframe" and getattr(args, "modes", None) is None:
        idle += [f"{flag} is for the wire frame" for flag, name in
                 (("--all-edges", "all_edges"), ("--line-width", "line_width"),
                  ("--wire-colour", "wire_colour")) if getattr(args, name) is not None]
    if (options.mode in ("wireframe", "flat") and args.interpolation is not None
            and getattr(args, "modes", None) is None and getattr(args, "vary", None) is None):
        idle.append(f"--interpolation does nothing in {options.mode} mode (it interpolates "
                    "nothing)")
    if not scene_file and args.tessellation is not None:
        idle.append("--tessellation is for scene files' curved objects, not a mesh file")
    if scene_file:
        idle += [f"{flag} frames bare mesh files; a scene file keeps its camera"
                 for flag, value in (("--up", args.up), ("--view", args.view)) if value is not None]
    for message in idle:
        warnings.warn(message, UserWarning, stacklevel=2)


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
    batch.add_argument("manifest", help="jobs: a .toml or .json manifest (README: Batches)")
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
    check.add_argument("--update", action="store_true",
                       help="approve the new pictures that fail: copy them into GOLDEN_DIR")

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
    from wgshade import __version__

    return __version__


def load_input(args: argparse.Namespace, cache: InputCache | None = None) -> Scene:
    """The scene a command works on: a .ray file, or a bare mesh framed (--view, --up, --fov)
    and lit by default; its options overridden by the command-line flags, its size by --size,
    its camera by --eye, --look and --fov, its materials by --material and --specpow.
    A `cache` keeps the loaded files' meshes for the next call (a batch's jobs)."""
    from dataclasses import replace

    from wgshade.framing import DEFAULT_FOV, DEFAULT_UP, DEFAULT_VIEW, frame
    from wgshade.geometry import load_mesh_objects
    from wgshade.scene import MESH_FILE_CREASE, InputError

    scene_file = args.input.lower().endswith(".ray")
    if scene_file:
        from wgshade.rayfile import KEEP_FILE_CREASE, Tessellation, load_scene

        tessellation = Tessellation(*args.tessellation) if args.tessellation is not None \
            else None
        crease = KEEP_FILE_CREASE if args.crease is CREASE_UNSET else args.crease
        scene = _loaded(cache, ("scene", os.path.realpath(args.input), tessellation, crease,
                                args.pn_triangles, args.split_t_junctions),
                        lambda: _refined_scene(load_scene(args.input, tessellation, crease,
                                                          getattr(args, "mode", None)), args))
        if args.size is not None:
            scene = replace(scene, camera=scene.camera.with_size(*args.size))
        if args.fov is not None:
            scene = replace(scene, camera=replace(scene.camera, fov=args.fov, vfov=None))
    else:
        crease = MESH_FILE_CREASE if args.crease is CREASE_UNSET else args.crease
        objects = _loaded(cache, ("mesh", os.path.realpath(args.input), crease,
                                  args.pn_triangles, args.split_t_junctions),
                          lambda: _refined_objects(load_mesh_objects(args.input, crease), args))
        width, height = args.size if args.size is not None else (512, 512)
        scene = frame(objects, width, height, view=args.view or DEFAULT_VIEW,
                      up=args.up or DEFAULT_UP,
                      fov=args.fov if args.fov is not None else DEFAULT_FOV)
    if args.camera is not None:
        from wgshade.cameras import load_camera

        for flag, value in (("--eye", args.eye), ("--look", args.look), ("--fov", args.fov),
                            ("--size", args.size), ("--projection", args.projection)):
            if value is not None:
                raise InputError(f"{flag} and --camera both give the camera: the camera file's "
                                 "intrinsics are for its own size and pose")
        scene = replace(scene, camera=load_camera(args.camera))
    if args.eye is not None or args.look is not None:
        scene = replace(scene, camera=replace(
            scene.camera, eye=args.eye if args.eye is not None else scene.camera.eye,
            look=args.look if args.look is not None else scene.camera.look))
    if args.projection is not None or args.view_height is not None:
        scene = replace(scene, camera=_projected(scene, args, scene_file))
    options = _chosen_options(args, scene.options)
    _warn_of_idle_flags(args, options, scene_file)
    return replace(scene, objects=_with_materials(scene.objects, args), options=options)


def _refined_objects(objects: list[Object], args: argparse.Namespace) -> list[Object]:
    """The objects' meshes with --split-t-junctions, then as --pn-triangles."""
    from dataclasses import replace

    from wgshade.refine import pn_triangles, split_t_junctions

    if args.split_t_junctions is not None:
        objects = [replace(obj, mesh=split_t_junctions(obj.mesh, args.split_t_junctions))
                   for obj in objects]
    if args.pn_triangles is not None:
        objects = [replace(obj, mesh=pn_triangles(obj.mesh, args.pn_triangles))
                   for obj in objects]
    return objects


def _refined_scene(scene: Scene, args: argparse.Namespace) -> Scene:
    from dataclasses import replace

    return replace(scene, objects=_refined_objects(scene.objects, args))


def _loaded(cache: InputCache | None, key: tuple[object, ...], load: Callable[[], T]) -> T:
    return load() if cache is None else cache.get(key, load)


def _with_materials(objects: list[Object], args: argparse.Namespace) -> list[Object]:
    """The objects with --material and --specpow, their meshes shared (uploaded once)."""
    from dataclasses import replace

    material, specpow = getattr(args, "material", None), getattr(args, "specpow", None)
    if material is None and specpow is None:
        return objects
    if specpow is not None and not (0.0 <= specpow <= 1e4):
        from wgshade.scene import InputError

        raise InputError(f"--specpow must be from 0 to 10000, got {specpow:g}")
    changed = []
    for obj in objects:
        surface = BRASS[material] if material is not None else obj.material
        if specpow is not None:
            surface = replace(surface, specpow=specpow)
        changed.append(replace(obj, material=surface))
    return changed


def animation(args: argparse.Namespace, scene: Scene) -> tuple[list[Scene], int] | None:
    """`render --frames N --frame I`: the N frames `animate` makes of the scene, and I; None
    for a still picture."""
    from wgshade.scene import InputError

    if args.frames is None:
        if args.frame is not None:
            raise InputError("--frame I needs --frames N (the animation's length)")
        if args.orbit_light or args.orbit_eye:
            raise InputError("--orbit-light and --orbit-eye need --frames N and --frame I")
        return None
    frame = args.frame if args.frame is not None else 0
    if not 0 <= frame < args.frames:
        raise InputError(f"--frame must be from 0 to {args.frames - 1}, got {frame}")
    from wgshade.tools import orbit

    return orbit(scene, args.frames, "eye" if args.orbit_eye else "light"), frame


def animation_frame(args: argparse.Namespace, scene: Scene, renderer: Renderer | None = None,
                    peak: float | None = None) -> tuple[Scene, float | None]:
    """The scene `render` draws (a frame, with --frames), and with normalise sequence the
    peak of all its animation's frames (found here unless given), else None."""
    frames = animation(args, scene)
    if frames is None:
        return scene, None
    scenes, frame = frames
    if scene.options.normalise != "sequence":
        return scenes[frame], None
    if peak is None:
        from wgshade.renderer import Renderer

        peak = (renderer or Renderer()).sequence_peak(scenes)
    return scenes[frame], peak


def render_flags() -> dict[str, argparse.Action]:
    """`wgshade render`'s flags by their dest (a batch's job keys)."""
    parser = build_parser()
    commands = next(action for action in parser._actions
                    if isinstance(action, argparse._SubParsersAction))
    render = commands.choices["render"]
    return {action.dest: action for action in render._actions if action.option_strings}


def _projected(scene: Scene, args: argparse.Namespace, scene_file: bool) -> Camera:
    """The camera with --projection and --view-height: a mesh file's orthographic camera
    fitted to it unless --view-height is given."""
    from dataclasses import replace

    import numpy as np

    from wgshade.framing import orthographic_framing
    from wgshade.scene import InputError

    camera = scene.camera
    projection = args.projection or camera.projection
    if args.view_height is not None and projection != "orthographic":
        raise InputError("--view-height is for the orthographic projection (add "
                         "--projection orthographic)")
    if projection == "orthographic" and args.view_height is None and not scene_file \
            and not camera.orthographic:
        points = [obj.mesh.vertices for obj in scene.objects]
        return orthographic_framing(camera, np.concatenate(points))
    return replace(camera, projection=projection,
                   view_height=args.view_height if args.view_height is not None
                   else camera.view_height)


# --flag: (the output it asks for, the kind of file it writes)
ARRAY_FLAGS = {"depth": ("depth", "depth"), "normals": ("normal", "normal"),
               "ids": ("object", "ids"), "positions": ("position", "position")}


def command_render(args: argparse.Namespace) -> int:
    import numpy as np

    from wgshade.output import (DEFAULT_DEPTH_SCALE, check_array_path, check_output_path,
                                encode_depth, encode_ids, encode_normals, encode_positions,
                                write_bytes_atomically, write_image)
    from wgshade.renderer import Renderer
    from wgshade.scene import InputError

    arrays = {flag: getattr(args, flag) for flag in ARRAY_FLAGS if getattr(args, flag)}
    if args.output is None and not arrays:
        raise InputError("nothing to write: give -o PICTURE, or --depth, --normals, --ids or "
                         "--positions")
    if args.depth_scale is not None and not (args.depth is not None
                                             and args.depth.lower().endswith(".png")):
        warnings.warn("--depth-scale is for a 16-bit depth PNG (--depth FILE.png)", UserWarning)
    scale = args.depth_scale if args.depth_scale is not None else DEFAULT_DEPTH_SCALE
    if not (np.isfinite(scale) and scale > 0):
        raise InputError(f"--depth-scale must be a number above 0, got {scale:g}")
    if args.output is not None:
        check_output_path(args.output)
    for flag, path in arrays.items():
        check_array_path(path, ARRAY_FLAGS[flag][1])
    renderer = Renderer()
    scene, peak = animation_frame(args, load_input(args), renderer)
    if scene.options.radiosity:
        _report_radiosity(renderer, scene)
    if not arrays:
        write_image(args.output, renderer.render(scene, peak=peak))
        return EXIT_OK
    outputs = (["colour"] if args.output is not None else []) + \
        [ARRAY_FLAGS[flag][0] for flag in arrays] + (["face"] if "ids" in arrays else [])
    result = renderer.render(scene, outputs=outputs, peak=peak)
    # Every file is encoded before any is written: a failure leaves none of them behind.
    encoded = {path: encode(path) for path, encode in {
        arrays.get("depth"): lambda path: encode_depth(result["depth"], path, scale),
        arrays.get("normals"): lambda path: encode_normals(result["normal"], path),
        arrays.get("ids"): lambda path: encode_ids(result["object"], result["face"], path),
        arrays.get("positions"): lambda path: encode_positions(result["position"], path),
    }.items() if path is not None}
    if args.output is not None:
        write_image(args.output, result["colour"])
    for path, data in encoded.items():
        write_bytes_atomically(path, data)
    return EXIT_OK


def _report_radiosity(renderer: Renderer, scene: Scene) -> None:
    """Solve the scene's radiosity before its picture, with a progress bar on a terminal;
    an interrupted solve (Ctrl-C) is said, and the picture drawn from what it has."""
    from wgshade.radiosity import terminal_progress

    options = scene.options
    solution = renderer.radiosity(scene, progress=terminal_progress(options.residual))
    if solution.interrupted:
        print(f"wgshade: radiosity interrupted after {solution.shots} shots: unshot energy "
              f"{solution.residual:.2%} of what was put in (asked {options.residual:.2%}); "
              "the picture shows the solution so far", file=sys.stderr)
    elif solution.residual >= options.residual:
        print(f"wgshade: radiosity stopped at {solution.shots} shots with unshot energy "
              f"{solution.residual:.2%} (asked {options.residual:.2%})", file=sys.stderr)


def command_compare(args: argparse.Namespace) -> int:
    from wgshade.output import check_output_path, write_image
    from wgshade.tools import compare, variants

    check_output_path(args.output)
    panels = variants(args.vary, args.modes)
    write_image(args.output, compare(load_input(args), panels))
    return EXIT_OK


def command_animate(args: argparse.Namespace) -> int:
    from wgshade.renderer import Renderer
    from wgshade.tools import check_animation_path, orbit, with_progress, write_animation

    check_animation_path(args.output)
    scene = load_input(args)
    scenes = orbit(scene, args.frames, "eye" if args.orbit_eye else "light")
    frames = with_progress(Renderer().frames(scenes), len(scenes), "rendering", args.quiet)
    count = write_animation(args.output, frames, args.fps)
    if not args.quiet:
        print(f"wrote {count} frames to {args.output}")
    return EXIT_OK


def command_profile(args: argparse.Namespace) -> int:
    from wgshade.output import check_output_path, write_bytes_atomically
    from wgshade.tools import plot_profile, profile, profile_csv

    check_output_path(args.output, (".png", ".svg", ".pdf"))
    if args.csv is not None:
        check_output_path(args.csv, (".csv",))
    scene = load_input(args)
    profiles = profile(scene, args.row, args.modes or ["flat", "gouraud", "phong"])
    plot_profile(profiles, args.row, args.output)
    if args.csv is not None:
        write_bytes_atomically(args.csv, profile_csv(profiles).encode())
    return EXIT_OK


def command_curves(args: argparse.Namespace) -> int:
    from wgshade.tools import plot_curves

    plot_curves(args.output)
    return EXIT_OK


def command_batch(args: argparse.Namespace) -> int:
    from wgshade.batch import run_batch

    if args.workers is not None and args.cluster is not None:
        warnings.warn("--workers is for local worker processes; the cluster has its own",
                      UserWarning)
    summary = run_batch(args.manifest, args.output, args.workers, args.cluster,
                        progress=not args.quiet)
    for result in summary.failed:
        print(f"wgshade: error: job {result.name}: {result.error}", file=sys.stderr)
    if not args.quiet:
        print(f"{summary.line()}; results in {os.path.join(args.output, 'results.json')}")
    return EXIT_OK if not summary.failed else EXIT_INTERNAL


def command_check(args: argparse.Namespace) -> int:
    from wgshade.golden import Tolerance, check_folder

    tolerance = Tolerance(args.max_diff, args.max_fraction, args.min_ssim)
    report = args.report or os.path.join(args.pictures, "report.html")
    comparisons, failures = check_folder(args.golden, args.pictures, tolerance, args.update,
                                         report)
    for failure in failures:
        print(f"{'approved' if args.update else 'FAILED'} {failure.comparison.name}: "
              f"{failure.comparison.reason}")
    print(f"{len(comparisons) - len(failures)} of {len(comparisons)} pictures pass; "
          f"report in {report}")
    return EXIT_OK if not failures or args.update else EXIT_INTERNAL


def command_serve(args: argparse.Namespace) -> int:
    from wgshade.resources import packaged_file
    from wgshade.server import serve

    if args.host not in ("127.0.0.1", "localhost", "::1"):
        warnings.warn(f"serving on {args.host}: anyone who can reach this machine can use the "
                      "explorer (and upload scene files to it)", UserWarning)
    if not 0 < args.port < 65536:
        from wgshade.scene import InputError

        raise InputError(f"--port must be 1 to 65535, got {args.port}")
    source = args.input or str(packaged_file("scenes", "four_modes.ray"))

    def ready(server: Any) -> None:
        host, port = server.server_address[:2]
        print(f"wgshade explorer of {os.path.basename(source)} at http://{host}:{port}/ "
              "(Ctrl-C to stop)", flush=True)

    serve(source, args.host, args.port, args.size, ready)
    return EXIT_OK


def command_info(args: argparse.Namespace) -> int:
    from importlib.metadata import PackageNotFoundError, version

    from wgshade.gpu import get_device

    for name, value in get_device().describe().items():
        print(f"{name}: {value}")
    for package in ("wgshade", "wgpu", "numpy", "trimesh", "imageio"):
        try:
            print(f"{package}: {version(package)}")
        except PackageNotFoundError:
            print(f"{package}: not installed")
    return EXIT_OK


def command_demo(args: argparse.Namespace) -> int:
    from wgshade.demo import write_demo

    index = write_demo(args.folder)
    print(f"wrote {index}")
    return EXIT_OK


def _show_warning(message: Warning | str, category: type[Warning], filename: str, lineno: int,
                  file: object = None, line: str | None = None) -> None:
    print(f"wgshade: warning: {message}", file=sys.stderr)


def run() -> None:
    """The `wgshade` command: main(), then out of the process at once, its streams flushed
    (every output file is written and closed by then). A normal exit tears down the device,
    its pipelines and llvmpipe's threads first: 80-90 ms of a cold render's 0.8 s, which the
    operating system does at no cost."""
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if getattr(args, "modes", None):   # each MODE argument a list (commas allowed)
        args.modes = [mode for group in args.modes for mode in group]
    warnings.showwarning = _show_warning  # type: ignore[assignment]
    handlers = {"render": command_render, "compare": command_compare,
                "animate": command_animate, "profile": command_profile,
                "curves": command_curves, "info": command_info, "demo": command_demo,
                "batch": command_batch, "check": command_check, "serve": command_serve}
    from wgshade.batch import WorkerError
    from wgshade.gpu import DeviceError
    from wgshade.scene import InputError

    try:
        return handlers[args.command](args)
    except InputError as error:
        print(f"wgshade: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (DeviceError, WorkerError) as error:
        print(f"wgshade: error: {error}", file=sys.stderr)
        return EXIT_INTERNAL
    except KeyboardInterrupt:
        print("wgshade: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # the last line of defence: one line, not a traceback
        if os.environ.get("WGSHADE_DEBUG"):
            raise
        message = str(error).strip().splitlines()
        print(f"wgshade: internal error: {type(error).__name__}: "
              f"{message[0] if message else ''} (set WGSHADE_DEBUG=1 for a traceback)",
              file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
