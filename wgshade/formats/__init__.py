"""Files in and out: the Rayshade scene language, mesh files and their materials, camera files,
pictures."""
