"""Rayshade's solid textures, as a material carries them: each evaluated at the shading point in
its own 3-D texture space (the point in the space of the object it was written after, moved by
the inverse of the texture's own transforms), in the order Rayshade applies them.

What each does (wgshade/model/textures.py in numpy, wgsl/model/textures.wgsl on the device):
`checker` puts its surface in every other unit cube; `marble`, `wood` and `fbm` scale the
ambient and diffuse colours (by a value, or a colour of a colour map); `bump` and `fbmbump`
perturb the shading normal.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING

import numpy as np

from wgshade.scene.errors import InputError

if TYPE_CHECKING:
    from wgshade.scene.materials import Material

# The kinds drawn, numbered from 1 as WGSL numbers them (bit 1 << k of Model.texture_kinds).
TEXTURE_KINDS: tuple[str, ...] = ("checker", "marble", "wood", "fbm", "bump", "fbmbump")
# The values each kind takes (Rayshade's grammar), in order.
TEXTURE_VALUES: dict[str, tuple[str, ...]] = {
    "checker": (),
    "marble": (),
    "wood": (),
    "fbm": ("offset", "scale", "h", "lambda", "octaves", "thresh"),
    "bump": ("size",),
    "fbmbump": ("offset", "scale", "h", "lambda", "octaves"),
}
# Octaves beyond this add nothing a picture of 8 bits shows, and bound the shader's loops.
MAX_OCTAVES = 32


@dataclass
class SolidTexture:
    """One of Rayshade's solid textures: its kind, `to_texture` (4 x 4) taking world points
    into its texture space, its values (TEXTURE_VALUES), the checker's other surface and a
    colour map (256 x 3, 0 to 1) where one is given."""

    kind: str
    to_texture: np.ndarray = field(default_factory=lambda: np.eye(4))
    values: tuple[float, ...] = ()
    surface: Material | None = None
    colormap: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in TEXTURE_KINDS:
            raise InputError(f"unknown texture {self.kind!r}; choose one of "
                             f"{', '.join(TEXTURE_KINDS)}")
        wanted = TEXTURE_VALUES[self.kind]
        if len(self.values) != len(wanted):
            raise InputError(f"texture {self.kind} takes {len(wanted)} values "
                             f"({' '.join(wanted) or 'none'}), got {len(self.values)}")
        self.values = tuple(float(value) for value in self.values)
        if not all(np.isfinite(self.values)):
            raise InputError(f"texture {self.kind}: values must be finite, got {self.values}")
        if "octaves" in wanted:
            octaves = self.values[wanted.index("octaves")]
            if octaves != int(octaves) or not 0 <= octaves <= MAX_OCTAVES:
                raise InputError(f"texture {self.kind}: octaves must be a whole number 0 to "
                                 f"{MAX_OCTAVES}, got {octaves:g}")
        if self.kind == "checker" and self.surface is None:
            raise InputError("texture checker needs a surface")
        self.to_texture = np.asarray(self.to_texture, np.float64)
        if self.to_texture.shape != (4, 4) or not np.all(np.isfinite(self.to_texture)):
            raise InputError("a texture's transform must be a finite 4 x 4 matrix")
        if self.colormap is not None:
            self.colormap = np.asarray(self.colormap, np.float64)
            if self.colormap.shape != (256, 3):
                raise InputError(f"a colour map has 256 RGB entries, got {self.colormap.shape}")

    def value(self, name: str) -> float:
        return self.values[TEXTURE_VALUES[self.kind].index(name)]

    def moved(self, matrix: np.ndarray) -> SolidTexture:
        """The texture of an object moved by `matrix` (4 x 4): it moves with the object."""
        return replace(self, to_texture=self.to_texture @ np.linalg.inv(matrix))

    @property
    def omega(self) -> float:
        """fBm's weight from octave to octave, lambda^-(1 + 2h)/2 (fbm.c)."""
        return float(self.value("lambda") ** (-0.5 * (1.0 + 2.0 * self.value("h"))))
