"""How far off a surface a ray starts.

The trace mode's rays start off each point by a share of the point's own magnitude and of its
distance from the eye (trace.wgsl's offset_at): what bounds the rounding of a point rebuilt
from depth (about 1e-7 of its distance) and of the scene's 32-bit coordinates, never the
scene's extent, so an infinite plane (a quad 1000 times the scene's reach) or a mesh 1e6
across changes nothing for a small object beside it. Radiosity's visibility rays take the same
share of each point's magnitude and its element's side (radiosity.wgsl's offset_at)."""

from __future__ import annotations

# The trace mode: this share of (the point's largest coordinate + its distance from the eye).
# For a unit scene seen from 6 units off, about 4e-4: some 1,000 times the depth's rounding,
# and like the share of the scene's size it replaces where no object is far larger than the rest.
RAY_OFFSET_SHARE = 6e-5
