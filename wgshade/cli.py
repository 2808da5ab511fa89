"""The `wgshade` command. Each subcommand imports only what it needs, so --help stays fast."""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from wgshade.inputs.flags import EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_OK, build_parser
from wgshade.inputs.load import animation_frame, load_input

if TYPE_CHECKING:
    from wgshade.renderer import Renderer
    from wgshade.scene.objects import Scene


# --flag: (the output it asks for, the kind of file it writes)
ARRAY_FLAGS = {"depth": ("depth", "depth"), "normals": ("normal", "normal"),
               "ids": ("object", "ids"), "positions": ("position", "position")}


def command_render(args: argparse.Namespace) -> int:
    import numpy as np

    from wgshade.formats.images import (
        DEFAULT_DEPTH_SCALE,
        check_array_path,
        check_distinct_paths,
        check_output_path,
        encode_depth,
        encode_ids,
        encode_normals,
        encode_positions,
        write_bytes_atomically,
        write_image,
    )
    from wgshade.renderer import Renderer
    from wgshade.scene.errors import InputError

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
        if path == "-":
            raise InputError(f"--{flag} -: standard output takes the picture alone (-o -); "
                             f"give --{flag} a file")
        check_array_path(path, ARRAY_FLAGS[flag][1])
    check_distinct_paths(({"-o": args.output} if args.output is not None else {})
                         | {f"--{flag}": path for flag, path in arrays.items()})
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
    from wgshade.radiosity.solver import terminal_progress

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
    from wgshade.figures.tools import compare, variants
    from wgshade.formats.images import check_output_path, write_image

    check_output_path(args.output)
    panels = variants(args.vary, args.modes)
    write_image(args.output, compare(load_input(args), panels))
    return EXIT_OK


def command_animate(args: argparse.Namespace) -> int:
    from wgshade.figures.tools import check_animation_path, orbit, with_progress, write_animation
    from wgshade.renderer import Renderer

    check_animation_path(args.output)
    scene = load_input(args)
    scenes = orbit(scene, args.frames, "eye" if args.orbit_eye else "light")
    frames = with_progress(Renderer().frames(scenes), len(scenes), "rendering", args.quiet)
    count = write_animation(args.output, frames, args.fps)
    if not args.quiet:
        print(f"wrote {count} frames to {args.output}")
    return EXIT_OK


def command_profile(args: argparse.Namespace) -> int:
    from wgshade.figures.tools import plot_profile, profile, profile_csv
    from wgshade.formats.images import check_output_path, write_bytes_atomically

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
    from wgshade.figures.tools import plot_curves

    plot_curves(args.output)
    return EXIT_OK


def command_batch(args: argparse.Namespace) -> int:
    from wgshade.batch.jobs import run_batch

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
    from wgshade.batch.golden import Tolerance, check_folder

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
    from wgshade.serve.server import host_and_port, serve

    if args.host not in ("127.0.0.1", "localhost", "::1"):
        warnings.warn(f"serving on {args.host}: anyone who can reach this machine can use the "
                      "explorer (and upload scene files to it)", UserWarning)
    if not 0 < args.port < 65536:
        from wgshade.scene.errors import InputError

        raise InputError(f"--port must be 1 to 65535, got {args.port}")
    source = args.input or str(packaged_file("scenes", "four_modes.ray"))

    def ready(server: Any) -> None:
        host, port = server.server_address[:2]
        print(f"wgshade explorer of {os.path.basename(source)} at "
              f"http://{host_and_port(host, port)}/ (Ctrl-C to stop)", flush=True)

    serve(source, args.host, args.port, args.size, ready)
    return EXIT_OK


def command_info(args: argparse.Namespace) -> int:
    from importlib.metadata import PackageNotFoundError, version

    from wgshade.gpu.device import get_device

    for name, value in get_device().describe().items():
        print(f"{name}: {value}")
    for package in ("wgshade", "wgpu", "numpy", "trimesh", "imageio"):
        try:
            print(f"{package}: {version(package)}")
        except PackageNotFoundError:
            print(f"{package}: not installed")
    return EXIT_OK


def command_demo(args: argparse.Namespace) -> int:
    from wgshade.figures.demo import write_demo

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
    from wgshade.batch.jobs import WorkerError
    from wgshade.gpu.device import DeviceError
    from wgshade.scene.errors import InputError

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
