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
   over the same grasps with nothing converted (`_rust_quality_many_seconds`):
   wall time, process CPU time, and CPU over wall (the cores kept busy).

Per call is timed by the thread's CPU time, so that the machine's other
work does not count, and reported for the best of interleaved rounds (the
least disturbed, as timeit advises) with the median difference beside it;
the many-grasp ratios are medians over the rounds. Run:

    python bench/python_quality.py            # after maturin develop --release

The per-call overhead in instructions, which no load disturbs:

    valgrind --tool=callgrind --callgrind-out-file=cg.out \
        python bench/python_quality.py --calls-only 500
    callgrind_annotate --inclusive=yes cg.out | grep -E "quality::quality|analysis::analyze|GraspSpec::build"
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
    """CPU seconds of this thread per call, from Python and in Rust, over the
    grasps in turn (both run on this thread: the thread's CPU time does not
    count the moments the machine runs something else)."""
    k = len(p)
    start = time.thread_time()
    for i in range(repeats):
        fg.quality(p[i % k], n[i % k], 0.5, metrics=metrics)
    python = (time.thread_time() - start) / repeats
    start = time.thread_time()
    _native._rust_quality_seconds(p, n, 0.5, repeats=repeats, metrics=metrics)
    rust = (time.thread_time() - start) / repeats
    return python, rust


def cpu_seconds():
    """CPU seconds of the whole process (every thread) so far."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def timed(f):
    """Wall and process CPU seconds of `f()`."""
    c0, t0 = cpu_seconds(), time.perf_counter()
    f()
    return time.perf_counter() - t0, cpu_seconds() - c0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=15)
    ap.add_argument("--many", type=int, default=100_000)
    ap.add_argument("--calls-only", type=int, metavar="N",
                    help="only make N quality calls, for callgrind")
    ap.add_argument("--metrics", help="with --calls-only: these figures (comma separated)")
    args = ap.parse_args()
    p, n = grasps(50)
    if args.calls_only:
        metrics = args.metrics.split(",") if args.metrics else None
        for i in range(args.calls_only):
            fg.quality(p[i % 50], n[i % 50], 0.5, metrics=metrics)
        return
    print(f"feelgrasp {fg.__version__}; {args.rounds} interleaved rounds")
    for metrics, repeats in [(None, 2000), (["force_closure"], 20000)]:
        rows = [per_call(p, n, metrics, repeats) for _ in range(args.rounds)]
        py = min(r[0] for r in rows)
        rust = min(r[1] for r in rows)
        median = statistics.median(r[0] - r[1] for r in rows)
        name = "all figures" if metrics is None else ",".join(metrics)
        print(f"quality ({name}): best round python {py * 1e6:.2f} us/call, rust {rust * 1e6:.2f} us/call, "
              f"overhead {(py - rust) * 1e6:.2f} us/call (median of the rounds' differences "
              f"{median * 1e6:.2f}; thread CPU time)")
    P, N = grasps(args.many, seed=7)
    for metrics in [["force_closure", "epsilon_l1"], None]:
        m = args.many if metrics else args.many // 10
        P_, N_ = P[:m], N[:m]
        rows = []
        for _ in range(args.rounds):
            rust = timed(lambda: _native._rust_quality_many_seconds(P_, N_, 0.5, metrics=metrics))
            py = timed(lambda: fg.quality_many(P_, N_, 0.5, metrics=metrics))
            rows.append((py, rust))
        med = lambda f: statistics.median(f(r) for r in rows)
        name = "all figures" if metrics is None else ",".join(metrics)
        print(f"quality_many ({name}, {m} grasps): python {m / med(lambda r: r[0][0]):,.0f} grasps/s, "
              f"rust {m / med(lambda r: r[1][0]):,.0f} grasps/s (wall); "
              f"python/rust wall {med(lambda r: r[0][0] / r[1][0]):.3f}, "
              f"cpu {med(lambda r: r[0][1] / r[1][1]):.3f}; "
              f"cpu/wall python {med(lambda r: r[0][1] / r[0][0]):.2f}, "
              f"rust {med(lambda r: r[1][1] / r[1][0]):.2f}")


if __name__ == "__main__":
    main()
