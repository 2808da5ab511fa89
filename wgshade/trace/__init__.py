"""The trace mode: the hierarchy over the scene's triangles and the rays cast through it."""
