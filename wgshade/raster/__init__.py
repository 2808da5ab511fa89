"""The raster modes' passes: the wire frame, constant, Gouraud and Phong shading of the uploaded
meshes."""
