"""Mesh maths in vectorised numpy: normals, checks, polygons, Rayshade's primitives tessellated,
refinements and framing."""
