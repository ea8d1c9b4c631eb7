#!/usr/bin/env python3
"""Cost of `feelgrasp quality` figures against the number of contacts.

Contacts uniform on the unit sphere (seeded), inward normals to the centre
(or, with --tilt T, `-p + T u` for `u` a random unit vector: lines that miss
the centre, so the line screws reach rank 6), hard fingers, mu 0.5, 8 cone
edges. Each figure is run alone (--metrics) in
its own process; the table gives the process's CPU time (user + system),
its peak memory (max RSS) and what the figure came out as: its value, or
the bounds and the limit that stopped it (docs/quality.md, "Limits").

    cargo build --release -p feelgrasp-cli
    python3 bench/scaling/quality_scaling.py [--sizes 10,30,100,...] [--bin PATH]
    python3 bench/scaling/quality_scaling.py --sizes 20,31,32 --tilt 0.5 --figures screw

Standard library only.
"""

import argparse
import json
import math
import os
import random
import subprocess
import tempfile

FIGURES = ["epsilon_l1", "epsilon_linf", "volume_l1", "screw"]


def unit(rng):
    while True:
        v = [rng.gauss(0.0, 1.0) for _ in range(3)]
        r = math.sqrt(sum(x * x for x in v))
        if r > 1e-9:
            return [x / r for x in v]


def sphere_grasp(k, seed, tilt):
    rng = random.Random(seed)
    contacts = []
    for _ in range(k):
        p = unit(rng)
        normal = [-x for x in p]
        if tilt:
            normal = [n + tilt * u for n, u in zip(normal, unit(rng))]
        contacts.append({"point": p, "normal": normal})
    return {"contacts": contacts, "mu": 0.5, "edges": 8}


GNU_TIME = "/usr/bin/time"


def run(binary, path, metric):
    """CPU seconds, peak MB and the JSON report of one run.

    The peak is GNU time's when it is installed; the child's own rusage
    otherwise, which also counts the pages of this Python process it was
    forked from (some 15 MB and more)."""
    out = tempfile.TemporaryFile()
    command = [binary, "quality", path, "--json", "--metrics", metric]
    peak_file = None
    if os.path.exists(GNU_TIME):
        peak_file = tempfile.NamedTemporaryFile("r", suffix=".txt")
        command = [GNU_TIME, "-f", "%M", "-o", peak_file.name] + command
    child = subprocess.Popen(command, stdout=out)
    _, status, usage = os.wait4(child.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{metric} on {path} failed")
    out.seek(0)
    report = json.load(out)
    peak_kb = usage.ru_maxrss
    if peak_file is not None:
        peak_kb = int(peak_file.read().split()[-1])
    return usage.ru_utime + usage.ru_stime, peak_kb / 1024.0, report


def outcome(report, metric):
    if metric == "screw":
        rays = report.get("repelling_rays")
        return "rays: too many supports" if rays is None else f"{len(rays)} rays"
    value = report.get(metric)
    if value is not None:
        return f"{value:.6g}"
    lo, hi = report.get(metric + "_bounds") or (None, None)
    why = next(e for e in report["errors"] if e.startswith(metric + ":"))
    limit = why.split("stopped at ")[-1].split(";")[0] if "stopped" in why else why
    if lo is None:
        return f"null ({limit})"
    return f"in [{lo:.6g}, {hi:.6g}] ({limit})"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10,30,50,100,200,500,1000,5000")
    ap.add_argument("--bin", default="target/release/feelgrasp")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tilt", type=float, default=0.0)
    ap.add_argument("--figures", default=",".join(FIGURES))
    args = ap.parse_args()
    print("| contacts | figure | CPU s | peak MB | result |")
    print("| ---: | --- | ---: | ---: | --- |")
    with tempfile.TemporaryDirectory() as tmp:
        for k in (int(s) for s in args.sizes.split(",")):
            path = os.path.join(tmp, f"sphere{k}.json")
            with open(path, "w") as f:
                json.dump(sphere_grasp(k, args.seed, args.tilt), f)
            for metric in args.figures.split(","):
                cpu, mb, report = run(args.bin, path, metric)
                print(f"| {k} | `{metric}` | {cpu:.2f} | {mb:.0f} | {outcome(report, metric)} |",
                      flush=True)


if __name__ == "__main__":
    main()
