"""How far off a surface a ray starts: one definition for the trace mode's rays and radiosity's."""

from __future__ import annotations

import numpy as np

# A fraction of the scene's size (the diagonal of its bounds): far enough past the 32-bit
# rounding of a point rebuilt from depth (about 1e-7 of its distance) that a surface does not
# shadow itself, near enough that a shadow cast by a touching object starts where it touches.
RAY_OFFSET = 1e-4


def ray_offset(low: np.ndarray, high: np.ndarray) -> float:
    """The offset for a scene whose bounds run from `low` to `high`."""
    return RAY_OFFSET * float(np.linalg.norm(np.asarray(high) - np.asarray(low)))
