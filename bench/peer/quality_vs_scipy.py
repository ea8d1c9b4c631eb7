#!/usr/bin/env python3
"""feelgrasp's restraint engine side by side with scipy's ConvexHull (qhull).

Generates N random 3-contact grasps (seeded), writes them as JSONL, runs

    target/release/feelgrasp quality --jsonl FILE --metrics force_closure,epsilon_l1

timing the whole process end to end, and on the scipy side builds the same
primitive wrenches (DESIGN.md conventions: cone edges
f_k = n + mu (cos a_k t1 + sin a_k t2), wrench (f; (p - c) x f / L), center =
centroid of the contacts, L = largest distance from the center to a contact)
and runs scipy.spatial.ConvexHull per grasp: force-closed iff every
hull.equations[:, -1] < 0 (strictly), epsilon = min(-offsets) then, 0
otherwise; a QhullError (degenerate input) means 0 / not closed.

It checks that the verdicts agree and that the epsilons agree to 1e-6
relative, lists every disagreeing line with its input, and prints a Markdown
table of throughputs and ratios (the scipy time counts only ConvexHull and the
check, which favours scipy). Exit code 1 if anything disagrees.

Grasp family (the same as crates/feelgrasp/benches/quality.rs): points p
uniform on the unit sphere, inward normals n = normalize(-p + 0.6 u) with u
uniform in the unit ball, mu 0.5, 8 edges, hard fingers.
"""

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.spatial import ConvexHull

try:
    from scipy.spatial import QhullError
except ImportError:  # older scipy
    from scipy.spatial.qhull import QhullError

ROOT = Path(__file__).resolve().parents[2]
MU = 0.5
EDGES = 8
REL_TOL = 1e-6
QHULL_ERRORS = [0]


def generate(n, seed):
    """n grasps as an array (n, 3 contacts, 2 [point, normal], 3). Drawn grasp
    by grasp, so a smaller --n gives a prefix of the larger set."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, 3, 2, 3))
    for k in range(n):
        p = rng.standard_normal((3, 3))
        p /= np.linalg.norm(p, axis=1, keepdims=True)
        u = rng.standard_normal((3, 3))
        u /= np.linalg.norm(u, axis=1, keepdims=True)
        u *= rng.random((3, 1)) ** (1.0 / 3.0)
        d = -p + 0.6 * u
        out[k, :, 0] = p
        out[k, :, 1] = d / np.linalg.norm(d, axis=1, keepdims=True)
    return out


def grasp_line(g):
    contacts = [{"point": [float(x) for x in g[i, 0]], "normal": [float(x) for x in g[i, 1]]} for i in range(3)]
    return json.dumps({"contacts": contacts, "mu": MU, "edges": EDGES}, separators=(",", ":"))


def tangent_basis(n):
    """t1 from the coordinate axis with the smallest |n_i| (lowest index on ties)."""
    e = np.zeros(3)
    e[int(np.argmin(np.abs(n)))] = 1.0
    t1 = e - n * e.dot(n)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


ANGLES = 2.0 * math.pi * np.arange(EDGES) / EDGES
COS, SIN = np.cos(ANGLES)[:, None], np.sin(ANGLES)[:, None]


def primitive_wrenches(g):
    """The 3 * EDGES primitive wrenches (f; (p - c) x f / L) of grasp g."""
    pts = g[:, 0]
    c = pts.mean(axis=0)
    r = pts - c
    lscale = float(np.max(np.linalg.norm(r, axis=1)))
    if lscale <= 0.0:
        lscale = 1.0
    out = []
    for i in range(3):
        n = g[i, 1] / np.linalg.norm(g[i, 1])
        t1, t2 = tangent_basis(n)
        f = n[None, :] + MU * (COS * t1[None, :] + SIN * t2[None, :])
        m = np.cross(r[i][None, :], f) / lscale
        out.append(np.hstack([f, m]))
    return np.vstack(out)


def scipy_quality(w):
    """(closed, epsilon, wall and CPU seconds spent in ConvexHull + the check)."""
    c0 = time.thread_time()
    t0 = time.perf_counter()
    try:
        hull = ConvexHull(w)
        off = hull.equations[:, -1]
        closed = bool(np.all(off < 0.0))
        eps = float(-off.max()) if closed else 0.0
    except QhullError:
        QHULL_ERRORS[0] += 1
        closed, eps = False, 0.0
    return closed, eps, time.perf_counter() - t0, time.thread_time() - c0


def zero_certificate(g):
    """Why epsilon is exactly 0, if it is for the classic reason: two contacts
    i, j whose forces all meet the line p_i p_j (zero moment about it), and a
    third contact k whose cone edges all have moments of one sign (or zero)
    about that line. Then the hyperplane of twists along that line holds the wrenches of
    i and j, every wrench of k lies on one side, and no torque about the line
    in the other sense can be resisted. Returns a description or None."""
    pts, nrm = g[:, 0], g[:, 1]
    for i, j, k in ((0, 1, 2), (0, 2, 1), (1, 2, 0)):
        axis = pts[j] - pts[i]
        axis /= np.linalg.norm(axis)
        n = nrm[k] / np.linalg.norm(nrm[k])
        t1, t2 = tangent_basis(n)
        f = n[None, :] + MU * (COS * t1[None, :] + SIN * t2[None, :])
        m = np.cross(pts[k] - pts[i], f) @ axis
        tol = 1e-12 * max(1.0, float(np.max(np.abs(m))))
        if np.all(m >= -tol) or np.all(m <= tol):
            return (f"contacts {i},{j} have zero moment about the line through them and contact {k}'s "
                    f"{EDGES} edges all turn it one way or not at all (|moment| >= {np.min(np.abs(m)):.3g}): "
                    f"the origin lies on a facet, epsilon is exactly 0")
    return None


def run_cli(binary, path):
    """Runs the CLI on a JSONL file; (results, wall seconds, CPU seconds)."""
    cmd = [str(binary), "quality", "--jsonl", str(path), "--metrics", "force_closure,epsilon_l1"]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    if proc.returncode != 0:
        sys.stderr.write(proc.stderr.decode(errors="replace"))
        sys.exit(f"{' '.join(cmd)} exited with {proc.returncode}")
    results = [json.loads(line) for line in proc.stdout.decode().splitlines()]
    return results, wall, cpu


def criterion_rate(name):
    """Grasps per second of a criterion benchmark of the `quality` group, if it has run."""
    d = ROOT / "target" / "criterion" / "quality" / name
    try:
        est = json.loads((d / "new" / "estimates.json").read_text())
        bench = json.loads((d / "new" / "benchmark.json").read_text())
        elements = bench["throughput"]["Elements"]
        return elements / (est["mean"]["point_estimate"] * 1e-9)
    except (OSError, KeyError, TypeError, ValueError):
        return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=10_000, help="number of grasps (default 10000)")
    ap.add_argument("--seed", type=int, default=1984, help="generator seed (default 1984)")
    ap.add_argument("--check-only", action="store_true", help="check agreement only, print no throughput table")
    ap.add_argument("--binary", default=str(ROOT / "target" / "release" / "feelgrasp"), help="the feelgrasp binary")
    ap.add_argument("--build", action="store_true", help="run cargo build --release -p feelgrasp-cli first, even if the binary exists")
    ap.add_argument("--out", default=str(ROOT / "target" / "peer"), help="directory for the JSONL files")
    args = ap.parse_args()

    binary = Path(args.binary)
    if args.build or not binary.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "feelgrasp-cli"], cwd=ROOT, check=True)

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    grasps = generate(args.n, args.seed)
    lines = [grasp_line(g) for g in grasps]
    mixed_path = out / f"grasps-{args.n}-{args.seed}.jsonl"
    mixed_path.write_text("\n".join(lines) + "\n")

    # scipy side: wrench construction untimed, ConvexHull + check timed per grasp.
    sp = [scipy_quality(primitive_wrenches(g)) for g in grasps]
    sp_wall = sum(s[2] for s in sp)
    sp_cpu = sum(s[3] for s in sp)
    sp_closed = [s[0] for s in sp]

    fg, fg_wall, fg_cpu = run_cli(binary, mixed_path)
    if len(fg) != len(lines):
        sys.exit(f"the CLI answered {len(fg)} lines for {len(lines)}")

    # Agreement.
    bad, explained = [], []
    max_rel, max_rel_line, n_compared = 0.0, None, 0
    for i, (s, r) in enumerate(zip(sp, fg)):
        if "error" in r or r.get("errors"):
            bad.append((i, f"feelgrasp error: {r.get('error') or r.get('errors')}"))
            continue
        fc, eps = r.get("force_closure"), r.get("epsilon_l1")
        eps = 0.0 if eps is None else eps
        if fc is not s[0]:
            why = zero_certificate(grasps[i]) if s[0] and not fc else None
            if why:
                explained.append(i)
            note = f"; explained: {why} (the qhull offset is rounding)" if why else "; UNEXPLAINED"
            bad.append((i, f"verdict: feelgrasp {fc}, scipy {s[0]} (epsilon feelgrasp {eps!r}, scipy {s[1]!r}){note}"))
            continue
        if s[0]:
            n_compared += 1
            rel = abs(eps - s[1]) / max(abs(eps), abs(s[1]))
            if rel > max_rel:
                max_rel, max_rel_line = rel, i + 1
            if rel > REL_TOL:
                bad.append((i, f"epsilon: feelgrasp {eps!r}, scipy {s[1]!r}, relative error {rel:.3e}"))
        elif eps != 0.0:
            bad.append((i, f"epsilon of a grasp not closed: feelgrasp {eps!r}"))

    fg_closed = [r.get("force_closure") is True for r in fg]
    both_closed = [i for i in range(args.n) if fg_closed[i] and sp_closed[i]]
    # The same check with a small tolerance on the qhull offsets (not the
    # criterion above; shown to tell rounding from real disagreement).
    tol_closed = [s[0] and s[1] > 1e-12 for s in sp]
    tol_agree = sum(1 for a, b in zip(fg_closed, tol_closed) if a == b)
    n_closed = sum(fg_closed)
    print(f"# feelgrasp vs scipy {scipy.__version__} ConvexHull (qhull), numpy {np.__version__}")
    print()
    print(f"{args.n} random 3-contact grasps (seed {args.seed}, mu {MU}, {EDGES} edges, hard): "
          f"{n_closed} force-closed by feelgrasp ({100.0 * n_closed / args.n:.1f} %), {sum(sp_closed)} by scipy "
          f"({QHULL_ERRORS[0]} QhullError); "
          f"input {mixed_path}")
    n_verdict_bad = sum(1 for _, what in bad if not what.startswith("epsilon:"))
    print(f"verdicts agree on {args.n - n_verdict_bad} / {args.n}; "
          f"epsilons compared on {n_compared} force-closed grasps, max relative error {max_rel:.3e}"
          + (f" (line {max_rel_line})" if max_rel_line else ""))
    print(f"with scipy's verdict read as 'epsilon > 1e-12' instead of 'every offset < 0', "
          f"verdicts agree on {tol_agree} / {args.n}")
    if bad:
        print()
        print(f"## {len(bad)} disagreement(s)")
        print()
        print(f"{len(explained)} of them are scipy rounding an exact zero epsilon to a tiny positive one"
              f" (certificate given); {len(bad) - len(explained)} unexplained")
        print()
        for i, what in bad:
            print(f"- line {i + 1}: {what}")
            print(f"  input: {lines[i]}")
    else:
        print("no disagreement (verdicts identical, epsilons within 1e-6 relative)")

    if not args.check_only:
        closed_idx = both_closed
        sp_wall_fc = sum(sp[i][2] for i in closed_idx)
        sp_cpu_fc = sum(sp[i][3] for i in closed_idx)
        fc_path = out / f"grasps-{args.n}-{args.seed}-closed.jsonl"
        fc_path.write_text("".join(lines[i] + "\n" for i in closed_idx))
        _, fg_wall_fc, fg_cpu_fc = run_cli(binary, fc_path)
        n_fc = len(closed_idx)

        def row(label, n, wall, cpu, base_cpu, base_wall):
            return (label, n, wall, cpu, n / cpu, (n / cpu) / base_cpu, (n / wall) / base_wall)

        base, base_w = args.n / sp_cpu, args.n / sp_wall
        base_fc = n_fc / sp_cpu_fc if n_fc else float("nan")
        base_fc_w = n_fc / sp_wall_fc if n_fc else float("nan")
        rows = [
            row("scipy ConvexHull + check (mixed)", args.n, sp_wall, sp_cpu, base, base_w),
            row("feelgrasp CLI, end to end (mixed)", args.n, fg_wall, fg_cpu, base, base_w),
            row("scipy ConvexHull + check (force-closed only)", n_fc, sp_wall_fc, sp_cpu_fc, base_fc, base_fc_w),
            row("feelgrasp CLI, end to end (force-closed only)", n_fc, fg_wall_fc, fg_cpu_fc, base_fc, base_fc_w),
        ]
        lib = [
            ("epsilon_l1_mixed", "feelgrasp library epsilon L1 (mixed, criterion)", base, base_w),
            ("epsilon_l1_force_closed", "feelgrasp library epsilon L1 (force-closed, criterion)", base_fc, base_fc_w),
            ("verdict_mixed", "feelgrasp library verdict (mixed, criterion)", base, base_w),
            ("epsilon_l1_6d_mixed", "feelgrasp library epsilon L1, 6-D method only (mixed, criterion)", base, base_w),
            ("epsilon_l1_6d_force_closed", "feelgrasp library epsilon L1, 6-D method only (force-closed, criterion)", base_fc, base_fc_w),
            ("verdict_6d_mixed", "feelgrasp library verdict, 6-D method only (mixed, criterion)", base, base_w),
        ]
        for name, label, b, bw in lib:
            rate = criterion_rate(name)
            if rate is not None:
                rows.append((label, None, None, None, rate, rate / b, rate / bw))
        print()
        print("| side | grasps | wall s | CPU s | grasps/s (CPU) | x scipy (CPU) | x scipy (wall) |")
        print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        for label, n, wall, cpu, rate, ratio, ratio_w in rows:
            cells = ["" if n is None else str(n), "" if wall is None else f"{wall:.3f}",
                     "" if cpu is None else f"{cpu:.3f}"]
            print(f"| {label} | {' | '.join(cells)} | {rate:,.0f} | {ratio:,.1f} | {ratio_w:,.1f} |")
        print()
        print("scipy times count only ConvexHull and the offsets check (the wrenches are built untimed);")
        print("the CLI times are the whole process (start-up, JSON in and out), CPU = the child's user + system")
        print("time. Ratios use CPU time (fair on a shared machine) and, last column, wall time. Criterion rows,")
        print("when present, are read from target/criterion (the library bench's own seeded set of the same")
        print("family, timed by the benchmark thread's CPU time, like the other rows).")
    return 1 if len(bad) > len(explained) else 0


if __name__ == "__main__":
    sys.exit(main())
