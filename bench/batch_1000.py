#!/usr/bin/env python3
"""Throughput of `feelgrasp batch`: objects per hour per core, and the
speed-up from one core to two (issue 12, "Performance").

The manifest holds COUNT objects: every tenth a built-in (vase, torus,
mug, bottle, box, sphere in turn, each under an id of its own), the rest
generated meshes of 20 480 triangles — icospheres of 27-35 mm radius
stretched into ellipsoids by seeded factors, like the 40 objects of
docs/performance.md's first batch entry, written as binary STL. The same
manifest is planned with `--jobs 1` and with `--jobs 2` (PAMH, goal hold,
top 5, as that entry), each into a fresh folder; the script checks that
both runs wrote the same grasps.jsonl byte for byte, and prints a
Markdown table: per run the wall time, the batch's own CPU time (user +
system), objects per hour (per core: divided by --jobs) and per CPU hour
(from the CPU time, which other load on the machine changes little), and
how much of the machine other processes used while it lasted (from
/proc/stat, less this run's own CPU time), so that a number taken on a
shared machine says so.

    cargo build --release -p feelgrasp-cli
    target/python-tests/bin/python bench/batch_1000.py [--count 1000] [--bin target/release/feelgrasp]

Needs numpy and trimesh (the test venv of .ci/run has both). The meshes
and the batch folders go in a temporary folder under target/ that is
removed at the end (about 1 GB per 1 000 objects and run), unless --keep.
"""

import argparse
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import trimesh

BUILTINS = ["vase", "torus", "mug", "bottle", "box", "sphere"]


def make_manifest(folder, count, builtin_every, seed):
    """Writes the meshes and `manifest.txt` in `folder`; its path."""
    rng = np.random.default_rng(seed)
    unit = trimesh.creation.icosphere(subdivisions=5, radius=1.0)
    lines = []
    for k in range(count):
        if k % builtin_every == 0:
            name = BUILTINS[(k // builtin_every) % len(BUILTINS)]
            lines.append(json.dumps({"mesh": f"builtin:{name}", "id": f"{name}_{k:04d}"}))
            continue
        radius = rng.uniform(0.027, 0.035)
        stretch = rng.uniform([0.85, 0.8, 0.85], [1.25, 1.0, 1.15])
        mesh = unit.copy()
        mesh.apply_scale(radius * stretch)
        path = os.path.join(folder, f"g{k:04d}.stl")
        mesh.export(path)
        lines.append(os.path.basename(path))
    manifest = os.path.join(folder, "manifest.txt")
    with open(manifest, "w") as f:
        f.write("\n".join(lines) + "\n")
    return manifest


def cpu_busy_seconds():
    """Seconds of CPU time the whole machine spent busy since boot."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    idle = fields[3] + fields[4]  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def run_batch(binary, manifest, out, jobs, goal):
    """Runs one batch; wall time, its own CPU time and the other
    processes' mean load (cores) while it ran."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    busy0, t0 = cpu_busy_seconds(), time.monotonic()
    cmd = [binary, "batch", manifest, "--out", out, "--goal", goal, "--jobs", str(jobs)]
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wall = time.monotonic() - t0
    busy = cpu_busy_seconds() - busy0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr}")
    own = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {
        "jobs": jobs,
        "wall": wall,
        "cpu": own,
        "others_cores": max(0.0, busy - own) / wall,
        "summary": done.stderr.strip().splitlines()[-1],
    }


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--count", type=int, default=1000, help="objects in the manifest")
    p.add_argument("--builtin-every", type=int, default=10, help="every Nth object is a built-in")
    p.add_argument("--jobs", default="1,2", help="thread counts to time, comma separated")
    p.add_argument("--goal", default="hold")
    p.add_argument("--seed", type=int, default=0, help="seed of the generated shapes")
    p.add_argument("--bin", default="target/release/feelgrasp")
    p.add_argument("--work", default="target", help="folder to make the temporary folder in")
    p.add_argument("--keep", action="store_true", help="keep the meshes and batch folders")
    p.add_argument("--json", help="also write the results to this file")
    args = p.parse_args()
    if args.count < 1 or args.builtin_every < 1:
        sys.exit("--count and --builtin-every must be at least 1")
    os.makedirs(args.work, exist_ok=True)
    # A kill (SIGTERM) still removes the temporary folder.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("stopped"))
    folder = tempfile.mkdtemp(prefix="batch1000-", dir=args.work)
    try:
        t0 = time.monotonic()
        manifest = make_manifest(folder, args.count, args.builtin_every, args.seed)
        print(f"{args.count} objects written in {time.monotonic() - t0:.0f} s to {folder}", flush=True)
        runs = []
        for jobs in [int(j) for j in args.jobs.split(",")]:
            out = os.path.join(folder, f"out-jobs{jobs}")
            r = run_batch(args.bin, manifest, out, jobs, args.goal)
            with open(os.path.join(out, "grasps.jsonl"), "rb") as f:
                r["grasps_jsonl"] = f.read()
            runs.append(r)
            print(f"--jobs {jobs}: {r['wall']:.1f} s; {r['summary']}", flush=True)
        same = all(r["grasps_jsonl"] == runs[0]["grasps_jsonl"] for r in runs)
        print(f"\nobjects: {args.count}; grasps.jsonl the same in every run: {same}\n")
        print("| run | wall time | CPU time | objects per hour | objects per hour per core "
              "| objects per CPU hour | other processes (cores, mean) |")
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        for r in runs:
            per_hour = 3600 * args.count / r["wall"]
            print(
                f"| `--jobs {r['jobs']}` | {r['wall']:.0f} s | {r['cpu']:.0f} s | {per_hour:.0f} "
                f"| {per_hour / r['jobs']:.0f} | {3600 * args.count / r['cpu']:.0f} "
                f"| {r['others_cores']:.2f} |"
            )
        if len(runs) > 1:
            print(f"\nspeed-up from --jobs {runs[0]['jobs']} to --jobs {runs[1]['jobs']}: "
                  f"{runs[0]['wall'] / runs[1]['wall']:.2f}")
        if args.json:
            for r in runs:
                del r["grasps_jsonl"]
            with open(args.json, "w") as f:
                json.dump({"count": args.count, "same_grasps": same, "runs": runs}, f, indent=1)
    finally:
        if not args.keep:
            shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
