"""An input loaded as `wgshade render` loads it: a scene file, or a mesh file framed and lit, with the flags applied."""

from __future__ import annotations

import argparse
import os
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING

from wgshade.inputs.flags import CREASE_UNSET, T

if TYPE_CHECKING:
    from wgshade.inputs.cache import InputCache
    from wgshade.renderer import Renderer
    from wgshade.scene.camera import Camera
    from wgshade.scene.objects import Object, Scene
    from wgshade.scene.options import RenderOptions
from wgshade.scene.materials import BRASS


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
    varied = getattr(args, "modes", None) is not None or getattr(args, "vary", None) is not None
    if not varied:
        given = [(flag, name) for flag, name in (
            ("--maxdepth", "maxdepth"), ("--fresnel", "fresnel"), ("--patch-size", "patch_size"),
            ("--elements", "elements"), ("--residual", "residual"), ("--specular", "specular"),
            ("--power", "power"), ("--specpow", "specpow")) if getattr(args, name, None) is not None]
        for flag, name in given:
            if name == "maxdepth" and options.mode != "trace":
                idle.append("--maxdepth is for the trace mode's rays (--mode trace)")
            elif name == "fresnel" and options.model != "physical":
                idle.append("--fresnel is for the physical model (--model physical)")
            elif name in ("patch_size", "elements", "residual") and not options.radiosity:
                idle.append(f"{flag} is for radiosity (--radiosity)")
            elif name in ("specular", "power", "specpow") and options.mode == "wireframe":
                idle.append(f"{flag} does nothing in the wire frame (it lights nothing)")
    if not scene_file and args.tessellation is not None:
        idle.append("--tessellation is for scene files' curved objects, not a mesh file")
    if scene_file:
        idle += [f"{flag} frames bare mesh files; a scene file keeps its camera"
                 for flag, value in (("--up", args.up), ("--view", args.view)) if value is not None]
    for message in idle:
        warnings.warn(message, UserWarning, stacklevel=2)


def load_input(args: argparse.Namespace, cache: InputCache | None = None) -> Scene:
    """The scene a command works on: a .ray file, or a bare mesh framed (--view, --up, --fov)
    and lit by default; its options overridden by the command-line flags, its size by --size,
    its camera by --eye, --look and --fov, its materials by --material and --specpow.
    A `cache` keeps the loaded files' meshes for the next call (a batch's jobs)."""
    from dataclasses import replace

    from wgshade.formats.meshes import load_mesh_objects
    from wgshade.geometry.framing import DEFAULT_FOV, DEFAULT_UP, DEFAULT_VIEW, frame
    from wgshade.scene.errors import InputError
    from wgshade.scene.objects import MESH_FILE_CREASE

    scene_file = args.input.lower().endswith(".ray")
    if scene_file:
        from wgshade.formats.rayfile import KEEP_FILE_CREASE, load_scene
        from wgshade.formats.rayshade.language import Tessellation

        tessellation = Tessellation(*args.tessellation) if args.tessellation is not None \
            else None
        crease = KEEP_FILE_CREASE if args.crease is CREASE_UNSET else args.crease
        mode = getattr(args, "mode", None)
        # The mode changes only the file's warnings (what a raster mode cannot draw), which
        # the cache tells again on each use: a trace job may not borrow a raster job's.
        drawn_by = None if mode is None else mode == "trace"
        scene = _loaded(cache, ("scene", os.path.realpath(args.input), tessellation, crease,
                                args.pn_triangles, args.split_t_junctions, drawn_by),
                        lambda: _refined_scene(load_scene(args.input, tessellation, crease,
                                                          mode), args))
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
        from wgshade.formats.cameras import load_camera

        for flag, value in (("--eye", args.eye), ("--look", args.look), ("--fov", args.fov),
                            ("--size", args.size)):
            if value is not None:
                raise InputError(f"{flag} and --camera both give the camera: the camera file's "
                                 "intrinsics are for its own size and pose")
        scene = replace(scene, camera=_calibrated(load_camera(args.camera), scene, args))
    if args.eye is not None or args.look is not None:
        scene = replace(scene, camera=replace(
            scene.camera, eye=args.eye if args.eye is not None else scene.camera.eye,
            look=args.look if args.look is not None else scene.camera.look))
    if args.camera is None and (args.projection is not None or args.view_height is not None):
        scene = replace(scene, camera=_projected(scene, args, scene_file))
    if args.camera is not None or args.eye is not None or args.look is not None:
        _warn_if_unseen(scene, args.camera)
    options = _chosen_options(args, scene.options)
    _warn_of_idle_flags(args, options, scene_file)
    return replace(scene, objects=_with_materials(scene.objects, args), options=options)


def _refined_objects(objects: list[Object], args: argparse.Namespace) -> list[Object]:
    """The objects' meshes with --split-t-junctions, then as --pn-triangles."""
    from dataclasses import replace

    from wgshade.geometry.refine import pn_triangles, split_t_junctions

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
        from wgshade.scene.errors import InputError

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
    from wgshade.scene.errors import InputError

    if args.frames is None:
        if args.frame is not None:
            raise InputError("--frame I needs --frames N (the animation's length)")
        if args.orbit_light or args.orbit_eye:
            raise InputError("--orbit-light and --orbit-eye need --frames N and --frame I")
        return None
    frame = args.frame if args.frame is not None else 0
    if not 0 <= frame < args.frames:
        raise InputError(f"--frame must be from 0 to {args.frames - 1}, got {frame}")
    from wgshade.figures.tools import orbit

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


def _projected(scene: Scene, args: argparse.Namespace, scene_file: bool) -> Camera:
    """The camera with --projection and --view-height: a mesh file's orthographic camera
    fitted to it unless --view-height is given."""
    from dataclasses import replace

    import numpy as np

    from wgshade.geometry.framing import orthographic_framing
    from wgshade.scene.errors import InputError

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


def _calibrated(camera: Camera, scene: Scene, args: argparse.Namespace) -> Camera:
    """A camera file's camera with --projection and --view-height, its pose and principal
    point kept. A perspective file made orthographic spans, unless --view-height says, what
    its vertical angle spans at the depth of the scene's middle (its look point moved there
    along the line of sight)."""
    from dataclasses import replace

    import numpy as np

    from wgshade.scene.errors import InputError

    projection = args.projection or camera.projection
    if projection == "perspective" and camera.orthographic:
        raise InputError(f"--projection perspective: {args.camera} is an orthographic camera; "
                         "a pinhole needs its focal lengths")
    if args.view_height is not None and projection != "orthographic":
        raise InputError("--view-height is for the orthographic projection (add "
                         "--projection orthographic)")
    if args.view_height is not None:
        return replace(camera, projection=projection, view_height=args.view_height)
    if projection == camera.projection:
        return camera
    points = np.concatenate([obj.mesh.vertices for obj in scene.objects])
    eye, forward = np.asarray(camera.eye), camera.basis()[2]
    depth = float(((points.min(axis=0) + points.max(axis=0)) / 2.0 - eye) @ forward)
    if not depth > 0.0:
        raise InputError(f"--projection orthographic: the scene's middle is behind the "
                         f"camera of {args.camera}; give its height (--view-height)")
    return replace(camera, look=tuple(eye + depth * forward), projection=projection)


def _warn_if_unseen(scene: Scene, camera_file: str | None) -> None:
    """Warn where the camera sees nothing of the scene: every vertex outside one side of its
    view (behind the eye, or beyond one edge of the picture). That is certain, however the
    faces join them; a camera that sees only faces' insides is not told."""
    import numpy as np

    if not scene.objects:
        return
    camera = scene.camera
    points = np.concatenate([obj.mesh.vertices for obj in scene.objects])
    clip = np.concatenate([points, np.ones((len(points), 1))], axis=1) @ \
        camera.view_projection(1.0, far=2.0).T
    x, y, w = clip[:, 0], clip[:, 1], clip[:, 3]
    outside = [np.all(x > w), np.all(x < -w), np.all(y > w), np.all(y < -w)]
    if not camera.orthographic:
        outside.append(np.all(w <= 0.0))   # w: the depth in front of the eye
    if any(outside):
        source = f"{camera_file}: the camera" if camera_file is not None else "the camera"
        hint = " (is its convention, opencv or opengl, or the pose's kind right?)" \
            if camera_file is not None else ""
        warnings.warn(f"{source} sees nothing of the scene{hint}", UserWarning, stacklevel=3)
