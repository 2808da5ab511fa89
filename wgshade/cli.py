"""The `wgshade` command. Each subcommand imports only what it needs, so --help stays fast."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, NoReturn

if TYPE_CHECKING:
    from wgshade.scene import RenderOptions, Scene

from wgshade.scene import (INTERPOLATIONS, NORMALISE_MODES, POWER_MODELS, SHADING_MODES,
                           SPECULAR_MODELS)

EXIT_OK, EXIT_INTERNAL, EXIT_BAD_INPUT = 0, 1, 2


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


def _add_shading_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--mode", choices=SHADING_MODES, help="shading mode (default phong)")
    parser.add_argument("--specular", choices=SPECULAR_MODELS,
                        help="(R.V)^n or (N.H)^n (default phong)")
    parser.add_argument("--power", choices=POWER_MODELS,
                        help="cos^n, or the notes' cos/(n - n cos + cos) (default exact)")
    parser.add_argument("--viewer", choices=("local", "infinite"),
                        help="V per point, or one V for a viewer at infinity (default local)")
    parser.add_argument("--interpolation", choices=INTERPOLATIONS,
                        help="perspective-correct or screen-space interpolation (default "
                             "perspective)")
    # `sequence` needs an animation; for one picture it is `frame`.
    parser.add_argument("--normalise", choices=NORMALISE_MODES[:-1],
                        help="keeping several lights in range: clip each channel, clamp each "
                             "light at 1/m, divide a pixel by its largest channel, or the "
                             "picture by its largest value (default saturate)")
    parser.add_argument("--gamma", type=float, help="output gamma (default 1: none)")
    parser.add_argument("--all-edges", action="store_true", default=None,
                        help="wire frame: show hidden edges too")
    parser.add_argument("--size", type=_size, metavar="WxH", help="image size")


def _chosen_options(args: argparse.Namespace, base: RenderOptions) -> RenderOptions:
    from dataclasses import replace

    chosen = {name: getattr(args, name) for name in
              ("mode", "specular", "power", "viewer", "interpolation", "normalise", "gamma",
               "all_edges") if getattr(args, name, None) is not None}
    return replace(base, **chosen)


class _Parser(argparse.ArgumentParser):
    """Usage errors in one line, exit code 2, like every other bad input."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"wgshade: error: {message} (see wgshade --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="wgshade",
        description="Headless renderer of the classic illumination and shading models "
                    "(wire frame, constant, Gouraud, Phong) on CPU Vulkan.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    render = commands.add_parser("render", help="render a scene or mesh file to a picture")
    render.add_argument("input", help="a Rayshade scene file (.ray), or a mesh file (OBJ, PLY, "
                                      "STL, GLB, ... through trimesh)")
    render.add_argument("--tessellation", type=_tessellation, metavar="S,N",
                        help="scene files: sphere subdivisions S and N segments around "
                             "cylinders, cones, discs and tori (default 4,64)")
    render.add_argument("-o", "--output", required=True, help="picture to write (.png, .jpg, ...)")
    _add_shading_options(render)

    demo = commands.add_parser("demo", help="render the notes' figures into a folder")
    demo.add_argument("folder", nargs="?", default="wgshade-demo",
                      help="where to write (default ./wgshade-demo)")

    commands.add_parser("info", help="print the Vulkan adapter, driver and package versions")
    return parser


def scene_for_mesh_file(path: str, size: tuple[int, int] | None) -> Scene:
    """A bare mesh, framed automatically and lit by a default key light and a fill light."""
    import numpy as np

    from wgshade.geometry import framing_camera, load_mesh_file
    from wgshade.materials import DEFAULT_MATERIAL
    from wgshade.scene import Light, Object, Scene

    mesh = load_mesh_file(path)
    width, height = size if size is not None else (512, 512)
    camera = framing_camera(mesh, width, height)
    right, up, forward = camera.basis()
    key = -0.6 * right + 0.8 * up - 0.7 * forward
    distance = float(np.linalg.norm(np.subtract(camera.eye, camera.look)))
    fill_position = np.asarray(camera.look) + distance * (0.8 * right - 0.2 * up - 0.6 * forward)
    return Scene(objects=[Object(mesh, DEFAULT_MATERIAL)],
                 lights=[Light.directional(tuple(key), (0.8, 0.8, 0.8)),
                         Light.point(tuple(fill_position), (0.35, 0.35, 0.35))],
                 camera=camera)


def command_render(args: argparse.Namespace) -> int:
    from wgshade.output import check_output_path, write_image
    from wgshade.renderer import Renderer

    check_output_path(args.output)
    if args.input.lower().endswith(".ray"):
        from wgshade.rayfile import Tessellation, load_scene

        tessellation = Tessellation()
        if args.tessellation is not None:
            tessellation.sphere_subdivisions, tessellation.segments = args.tessellation
        scene = load_scene(args.input, tessellation)
    else:
        scene = scene_for_mesh_file(args.input, args.size)
    options = _chosen_options(args, scene.options)
    image = Renderer().render(scene, options, size=args.size)
    write_image(args.output, image)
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


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    warnings.showwarning = _show_warning  # type: ignore[assignment]
    handlers = {"render": command_render, "info": command_info, "demo": command_demo}
    from wgshade.gpu import DeviceError
    from wgshade.scene import InputError

    try:
        return handlers[args.command](args)
    except InputError as error:
        print(f"wgshade: error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except DeviceError as error:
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
