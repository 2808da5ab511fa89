"""Radiosity solutions kept across frames, and the scenes as drawn from them: frames that move
only the eye (or change the mode) reuse the solution, and its drawn objects while the eye
sees the same side of each two-sided surface."""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from wgshade.gpu.device import Device
from wgshade.gpu.kept import KeptByIdentity
from wgshade.radiosity.elements import Solution
from wgshade.radiosity.shown import radiosity_scene, seen_from_behind
from wgshade.radiosity.solver import solve
from wgshade.scene.errors import SceneWarning
from wgshade.scene.objects import Object, Scene
from wgshade.scene.options import RenderOptions


def warn_of_radiosity(scene: Scene, options: RenderOptions) -> None:
    """What radiosity draws, or its absence leaves undrawn, said rather than passed over."""
    if not options.radiosity and any(max(obj.material.emit) > 0.0 for obj in scene.objects):
        warnings.warn("'emit' is drawn with radiosity only (--radiosity): without it emitters "
                      "are lit as any surface", SceneWarning, stacklevel=4)
    if options.radiosity and any(obj.material.texture is not None or obj.mesh.colours is not None
                                 for obj in scene.objects):
        warnings.warn("radiosity takes each surface's one diffuse colour: its textures and "
                      "vertex colours are not drawn with it", SceneWarning, stacklevel=4)
    if options.radiosity and scene.solids:
        warnings.warn("radiosity meshes each CSG solid as the union of its objects (the trace "
                      "mode's rays see the solid itself)", SceneWarning, stacklevel=4)


class RadiositySolutions:
    """The last scene's solution (kept for its meshes, materials, lights and the options that
    shape it; an interrupted one too: the picture shows what it has) and its objects as drawn
    with it."""

    def __init__(self) -> None:
        self._solutions: KeptByIdentity[Solution] = KeptByIdentity()
        self._drawn: KeptByIdentity[list[Object]] = KeptByIdentity()

    def solution(self, device: Device, scene: Scene, options: RenderOptions,
                 progress: Callable[[float, int], None] | None = None) -> Solution:
        key = (repr([(obj.material.diffuse, obj.material.emit, obj.cull)
                     for obj in scene.objects]),
               repr(scene.lights), options.patch_size, options.residual, options.elements)

        def solved() -> Solution:
            with device.lock:
                return solve(scene, options.patch_size, options.residual,
                             elements_cut=options.elements, device=device, progress=progress)

        return self._solutions.get([obj.mesh for obj in scene.objects], key, solved)

    def drawn(self, device: Device, scenes: Sequence[Scene], options: RenderOptions
              ) -> list[Scene]:
        """The scenes as drawn: with radiosity, each from its solution (radiosity_scene)."""
        if not options.radiosity:
            return list(scenes)
        drawn = []
        for scene in scenes:
            solution = self.solution(device, scene, options)
            # (the sides seen change only where the eye crosses a two-sided patch's plane)
            sides = np.packbits(seen_from_behind(solution, scene.camera)).tobytes()
            objects = self._drawn.get(
                [solution, *(obj.material for obj in scene.objects)],
                (options.mode == "trace", sides),
                lambda: radiosity_scene(scene, solution, options.mode).objects)
            drawn.append(replace(scene, objects=objects))
        return drawn
