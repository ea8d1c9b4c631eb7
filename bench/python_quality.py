"""Python overhead of feelgrasp.quality, and the throughput of
feelgrasp.quality_many against the library's own (issue 13).

For the same random 3-contact grasps (the family of
crates/feelgrasp/benches/quality.rs: points on the unit sphere, inward
normals tilted by 0.6 of a ball sample, mu 0.5, 8 edges, hard fingers):

1. per call: `quality(points, normals, 0.5)` from Python (the arrays read,
   the grasp built, the analysis, the dict built) against the library's
   own time for the same work in Rust, no Python in the loop (the grasp
   built from the same numbers and analysed: `_rust_quality_seconds`);
   the difference is the Python overhead. For the full analysis, and for
   `metrics=["force_closure"]`, whose analysis is short.
2. many: `quality_many` on 100 000 grasps against the library's rayon loop
   over the same grasps with nothing converted (`_rust_quality_many_seconds`),
   and the CPU time over the wall time of the call.

Each figure is the median of interleaved rounds. Run:

    python bench/python_quality.py            # after maturin develop --release
"""

import argparse
import resource
import statistics
import time

import numpy as np

import feelgrasp as fg
from feelgrasp import _native


def grasps(n, seed=1984):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(n, 3, 3))
    p /= np.linalg.norm(p, axis=2, keepdims=True)
    d = -p + 0.6 * rng.uniform(-1, 1, size=(n, 3, 3))
    return p, d / np.linalg.norm(d, axis=2, keepdims=True)


def per_call(p, n, metrics, repeats):
    """Seconds per call from Python and in Rust, over the grasps in turn."""
    k = len(p)
    start = time.perf_counter()
    for i in range(repeats):
        fg.quality(p[i % k], n[i % k], 0.5, metrics=metrics)
    python = (time.perf_counter() - start) / repeats
    rust = _native._rust_quality_seconds(p, n, 0.5, repeats=repeats, metrics=metrics)
    return python, rust


def cpu_seconds():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--many", type=int, default=100_000)
    args = ap.parse_args()
    p, n = grasps(50)
    print(f"feelgrasp {fg.__version__}; median of {args.rounds} rounds")
    for metrics, repeats in [(None, 2000), (["force_closure"], 20000)]:
        rows = [per_call(p, n, metrics, repeats) for _ in range(args.rounds)]
        py = statistics.median(r[0] for r in rows)
        rust = statistics.median(r[1] for r in rows)
        over = statistics.median(r[0] - r[1] for r in rows)
        name = "all figures" if metrics is None else ",".join(metrics)
        print(f"quality ({name}): python {py * 1e6:.2f} us/call, rust {rust * 1e6:.2f} us/call, "
              f"overhead {over * 1e6:.2f} us/call")
    P, N = grasps(args.many, seed=7)
    for metrics in [["force_closure", "epsilon_l1"], None]:
        m = args.many if metrics else args.many // 10
        rows = []
        for _ in range(args.rounds):
            rust = _native._rust_quality_many_seconds(P[:m], N[:m], 0.5, metrics=metrics)
            c0, t0 = cpu_seconds(), time.perf_counter()
            fg.quality_many(P[:m], N[:m], 0.5, metrics=metrics)
            wall = time.perf_counter() - t0
            rows.append((wall, rust, (cpu_seconds() - c0) / wall))
        wall = statistics.median(r[0] for r in rows)
        rust = statistics.median(r[1] for r in rows)
        ratio = statistics.median(r[0] / r[1] for r in rows)
        cores = statistics.median(r[2] for r in rows)
        name = "all figures" if metrics is None else ",".join(metrics)
        print(f"quality_many ({name}, {m} grasps): python {m / wall:,.0f} grasps/s, "
              f"rust {m / rust:,.0f} grasps/s, python/rust time {ratio:.3f}, "
              f"cpu/wall {cores:.2f}")


if __name__ == "__main__":
    main()
