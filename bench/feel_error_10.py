#!/usr/bin/env python3
"""Feel error against the number of grasps for 10 objects (issue 11).

The six built-ins and four made meshes (the 80 x 70 x 30 mm box and the
cylinder of 25 mm radius and 100 mm length of docs/feel.md, an ellipsoid
of 40 x 30 x 25 mm semi-axes and a capsule of 20 mm radius, 60 mm long
between its caps) are each explored with `feelgrasp feel --grasps N
--plots DIR`, all into one folder, so that DIR/feel_error.svg holds the
ten curves and DIR/feel_error.json their numbers. Prints a Markdown table:
the solid's and the implicit surface's Chamfer distance (mm) after each
grasp ("-" before there are enough contacts to learn from).

    cargo build --release -p feelgrasp-cli
    target/python-tests/bin/python bench/feel_error_10.py --out target/feel-error-10 [--grasps 8]

Needs trimesh (the test venv of .ci/run has it).
"""

import argparse
import json
import os
import subprocess
import sys
import time

import trimesh

BUILTINS = ["sphere", "box", "vase", "torus", "mug", "bottle"]


def made_meshes(folder):
    """The four made meshes, binary STL in metres; their paths."""
    shapes = {
        "box_80x70x30": trimesh.creation.box(extents=[0.08, 0.07, 0.03]),
        "cylinder_r25_l100": trimesh.creation.cylinder(radius=0.025, height=0.1, sections=96),
        "ellipsoid_40x30x25": trimesh.creation.icosphere(subdivisions=5, radius=1.0),
        "capsule_r20_l60": trimesh.creation.capsule(radius=0.02, height=0.06, count=[48, 48]),
    }
    shapes["ellipsoid_40x30x25"].apply_scale([0.04, 0.03, 0.025])
    paths = []
    for name, mesh in shapes.items():
        path = os.path.join(folder, f"{name}.stl")
        mesh.export(path)
        paths.append(path)
    return paths


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", required=True, help="the --plots folder (and the made meshes)")
    p.add_argument("--grasps", type=int, default=8)
    p.add_argument("--bin", default="target/release/feelgrasp")
    args = p.parse_args()
    os.makedirs(args.out, exist_ok=True)
    data_file = os.path.join(args.out, "feel_error.json")
    if os.path.exists(data_file):
        os.remove(data_file)  # start afresh: only these ten curves
    objects = [f"builtin:{b}" for b in BUILTINS] + made_meshes(args.out)
    for obj in objects:
        t0 = time.monotonic()
        cmd = [args.bin, "feel", obj, "--grasps", str(args.grasps), "--plots", args.out]
        done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if done.returncode != 0:
            sys.exit(f"{' '.join(cmd)}: {done.stderr}")
        print(f"{obj}: {time.monotonic() - t0:.1f} s", file=sys.stderr, flush=True)
    with open(data_file) as f:
        curves = json.load(f)["objects"]

    def mm(v):
        return "-" if v is None else f"{v:.2f}"

    head = " | ".join(f"{k}" for k in range(1, args.grasps + 1))
    print("Chamfer distance (mm) of the solid / of the implicit surface after each grasp:\n")
    print(f"| object | contacts after {args.grasps} | solid | {head} |")
    print("| --- | ---: | --- |" + " ---: |" * args.grasps)
    for obj in objects:
        name = obj if obj.startswith("builtin:") else os.path.basename(obj)[:-4]
        points = curves[obj]
        cells = " | ".join(f"{mm(q['solid_chamfer_mm'])} / {mm(q['implicit_chamfer_mm'])}" for q in points)
        solid = next((q["solid"] for q in reversed(points) if q["solid"]), "-")
        print(f"| {name} | {points[-1]['contacts']} | {solid} | {cells} |")


if __name__ == "__main__":
    main()
