"""The cold-start floor: process start to PNG on disk for the raw wgpu-py Blinn-Phong draw.

    .venv/bin/python benchmarks/raw_cold.py MESH.ply OUT.png [SIZE]

Loads the mesh with trimesh, takes the normals from the sphere's positions (trimesh's own
vertex normals are far slower without scipy), makes a device, draws once with the floor's
pipeline (benchmarks/floor.py), reads back and writes the PNG with imageio. No wgshade code.
"""

from __future__ import annotations

import os
import sys

import imageio.v3 as iio
import numpy as np
import trimesh

sys.path.insert(0, os.path.dirname(__file__))

import wgpu  # noqa: E402
from floor import Floor  # noqa: E402


def main() -> None:
    mesh_path, output = sys.argv[1], sys.argv[2]
    size = int(sys.argv[3]) if len(sys.argv) > 3 else 1024
    mesh = trimesh.load(mesh_path, process=False)
    vertices = np.asarray(mesh.vertices)
    normals = vertices / np.linalg.norm(vertices, axis=1, keepdims=True)
    device = wgpu.gpu.request_adapter_sync().request_device_sync()
    focal = 1.0 / np.tan(np.radians(20.0))
    near, far = 0.1, 100.0
    view = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0], [0, 1, 0, 3.2], [0, 0, 0, 1]])
    projection = np.array([[focal, 0, 0, 0], [0, focal, 0, 0],
                           [0, 0, far / (far - near), -far * near / (far - near)], [0, 0, 1, 0]])
    floor = Floor(device, vertices, np.asarray(mesh.faces), normals, projection @ view,
                  np.array([0.0, -3.2, 0.0]), size, size)
    iio.imwrite(output, floor.blinn_frame())


if __name__ == "__main__":
    main()
