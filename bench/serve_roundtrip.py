#!/usr/bin/env python3
"""Round trip of `feelgrasp serve` requests on localhost (docs/performance.md).

Starts `feelgrasp serve --listen 0`, connects one client over TCP, and sends
requests one at a time (each waits for its answer), timing every round trip
with perf_counter_ns: the median and the 99th percentile per kind of request.
The first `--warmup` requests of each kind are not counted (the caches fill
there). Standard library only.

    python3 bench/serve_roundtrip.py [--feelgrasp target/release/feelgrasp] [--count 20000]
"""

import argparse
import json
import socket
import statistics
import subprocess
import sys
import time

# The README's grasp: three hard fingers 120 degrees apart on the unit circle.
GRASP = {
    "contacts": [
        {"point": [1, 0, 0], "normal": [-1, 0, 0]},
        {"point": [-0.5, 0.8660254, 0], "normal": [0.5, -0.8660254, 0]},
        {"point": [-0.5, -0.8660254, 0], "normal": [0.5, 0.8660254, 0]},
    ],
    "mu": 0.5,
}

KINDS = {
    # Refused by the reading thread itself: the transport and one hand-off.
    "baseline: unknown op (no worker)": {"op": "none"},
    "quality, force_closure + epsilon_l1": {
        "op": "quality", "grasp": GRASP, "metrics": ["force_closure", "epsilon_l1"]},
    "quality, force_closure": {"op": "quality", "grasp": GRASP, "metrics": ["force_closure"]},
    "quality, every figure (the default)": {"op": "quality", "grasp": GRASP},
    "hand_fk, PAMH": {"op": "hand_fk", "joints": [0, 0.3, 0.2, 0.5, 0.4, 0.5, 0.4]},
}


def percentile(sorted_values, q):
    """The q-quantile (0..1) of sorted values, nearest rank."""
    k = min(len(sorted_values) - 1, max(0, round(q * (len(sorted_values) - 1))))
    return sorted_values[k]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--feelgrasp", default="target/release/feelgrasp")
    ap.add_argument("--count", type=int, default=20000, help="timed requests per kind")
    ap.add_argument("--warmup", type=int, default=500)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()

    cmd = [args.feelgrasp, "serve", "--listen", "127.0.0.1:0"]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        address = json.loads(server.stdout.readline())["listening"]
        host, port = address.rsplit(":", 1)
        sock = socket.create_connection((host, int(port)))
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        reader = sock.makefile("rb")
        next_id = 0
        print(f"{'request':40} {'n':>7} {'median µs':>10} {'p99 µs':>9} {'mean µs':>9}")
        for name, body in KINDS.items():
            times = []
            for k in range(args.warmup + args.count):
                next_id += 1
                line = (json.dumps(dict(body, id=next_id)) + "\n").encode()
                t0 = time.perf_counter_ns()
                sock.sendall(line)
                answer = reader.readline()
                t1 = time.perf_counter_ns()
                if k == 0:
                    got = json.loads(answer)
                    assert got["id"] == next_id and got["ok"] == (body["op"] != "none"), got
                if k >= args.warmup:
                    times.append((t1 - t0) / 1000.0)
            times.sort()
            print(f"{name:40} {len(times):7d} {statistics.median(times):10.1f} "
                  f"{percentile(times, 0.99):9.1f} {statistics.fmean(times):9.1f}")
        print()
        print("the same quality work without the service (feelgrasp quality --jsonl, "
              f"{args.count} lines, wall time per line):")
        for name, body in KINDS.items():
            if body["op"] != "quality":
                continue
            cmd = [args.feelgrasp, "quality", "--jsonl", "-"]
            if "metrics" in body:
                cmd += ["--metrics", ",".join(body["metrics"])]
            text = (json.dumps(GRASP) + "\n") * args.count
            t0 = time.perf_counter_ns()
            subprocess.run(cmd, input=text, text=True, stdout=subprocess.DEVNULL, check=True)
            t1 = time.perf_counter_ns()
            print(f"  {name:40} {(t1 - t0) / 1000.0 / args.count:9.1f} µs")
        next_id += 1
        sock.sendall((json.dumps({"id": next_id, "op": "shutdown"}) + "\n").encode())
        reader.readline()
        sock.close()
        server.wait(timeout=60)
    finally:
        if server.poll() is None:
            server.kill()
    return server.returncode


if __name__ == "__main__":
    sys.exit(main())
