"""How far off a surface a ray starts.

The trace mode's rays start off each point by a share of the point's own magnitude and of its
distance from the eye (trace.wgsl's offset_at): what bounds the rounding of a point rebuilt
from depth (about 1e-7 of its distance) and of the scene's 32-bit coordinates, never the
scene's extent, so an infinite plane (a quad 1000 times the scene's reach) or a mesh 1e6
across changes nothing for a small object beside it. Radiosity's visibility rays still start
a share of the scene's size off its elements (RAY_OFFSET)."""

from __future__ import annotations

import numpy as np

# The trace mode: this share of (the point's largest coordinate + its distance from the eye).
# For a unit scene seen from 6 units off, about 4e-4: some 1,000 times the depth's rounding,
# and like the share of the scene's size it replaces where no object is far larger than the rest.
RAY_OFFSET_SHARE = 6e-5
# Radiosity: a fraction of the scene's size (the diagonal of its bounds).
RAY_OFFSET = 1e-4


def ray_offset(low: np.ndarray, high: np.ndarray) -> float:
    """Radiosity's offset for a scene whose bounds run from `low` to `high`."""
    return RAY_OFFSET * float(np.linalg.norm(np.asarray(high) - np.asarray(low)))
