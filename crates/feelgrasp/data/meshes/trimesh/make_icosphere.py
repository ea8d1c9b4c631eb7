"""Writes icosphere_normals_colours.ply: trimesh's icosphere (4 subdivisions,
radius 0.05 m, 2562 vertices, 5120 faces) with vertex normals and vertex
colours, as binary little-endian PLY, and prints trimesh's volume of it.

    python3 -m pip install -r requirements.txt
    python3 make_icosphere.py
"""
import numpy as np
import trimesh

mesh = trimesh.creation.icosphere(subdivisions=4, radius=0.05)
# A colour per vertex from its height, so the file carries red/green/blue/alpha.
t = (mesh.vertices[:, 2] - mesh.vertices[:, 2].min()) / np.ptp(mesh.vertices[:, 2])
colours = np.stack([255 * t, 255 * (1 - t), np.full_like(t, 128), np.full_like(t, 255)], axis=1)
mesh.visual.vertex_colors = colours.astype(np.uint8)
data = trimesh.exchange.ply.export_ply(mesh, encoding="binary", vertex_normal=True)
with open("icosphere_normals_colours.ply", "wb") as f:
    f.write(data)
# Read it back with trimesh, so the volume is of the numbers in the file.
back = trimesh.load("icosphere_normals_colours.ply", process=False)
print(len(back.vertices), len(back.faces), repr(back.volume), repr(back.area))
