"""What a frame leaves: normalisation into pictures and the attribute outputs (depth, normals,
ids)."""
