#!/usr/bin/env python3
"""Round trip of `feelgrasp serve` requests on localhost (docs/performance.md).

For each kind of request: starts `feelgrasp serve --listen 127.0.0.1:0`,
connects one client over TCP and sends requests one at a time (each waits
for its answer), timing every round trip with perf_counter_ns: the median,
the 99th percentile and the mean. The first `--warmup` requests are not
counted (the caches fill there). Also the service's CPU time per request
(user + system of all its threads, from wait4), which depends less on what
else the machine runs, and the CPU time of the same quality work through
`feelgrasp quality --jsonl`. Standard library only.

    python3 bench/serve_roundtrip.py [--feelgrasp target/release/feelgrasp] [--count 20000]
"""

import argparse
import json
import os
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


def serve_kind(args, body):
    """Starts a service, times `--count` round trips of `body` after
    `--warmup` untimed ones, shuts it down; the round trips (µs) and the
    service's CPU time (user + system, all threads) per request (µs)."""
    cmd = [args.feelgrasp, "serve", "--listen", "127.0.0.1:0"]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    server = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        address = json.loads(server.stdout.readline())["listening"]
        host, port = address.rsplit(":", 1)
        sock = socket.create_connection((host, int(port)))
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        reader = sock.makefile("rb")
        times = []
        for k in range(args.warmup + args.count):
            line = (json.dumps(dict(body, id=k)) + "\n").encode()
            t0 = time.perf_counter_ns()
            sock.sendall(line)
            answer = reader.readline()
            t1 = time.perf_counter_ns()
            if k == 0:
                got = json.loads(answer)
                assert got["id"] == k and got["ok"] == (body["op"] != "none"), got
            if k >= args.warmup:
                times.append((t1 - t0) / 1000.0)
        sock.sendall(b'{"id": "end", "op": "shutdown"}\n')
        reader.readline()
        sock.close()
        _, status, usage = os.wait4(server.pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0
        cpu = (usage.ru_utime + usage.ru_stime) * 1e6 / (args.warmup + args.count + 1)
        return sorted(times), cpu
    finally:
        if server.poll() is None and server.returncode is None:
            try:
                server.kill()
            except ProcessLookupError:
                pass


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--feelgrasp", default="target/release/feelgrasp")
    ap.add_argument("--count", type=int, default=20000, help="timed requests per kind")
    ap.add_argument("--warmup", type=int, default=500)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'request':40} {'n':>7} {'median µs':>10} {'p99 µs':>9} {'mean µs':>9} {'CPU µs':>8}")
    for name, body in KINDS.items():
        times, cpu = serve_kind(args, body)
        print(f"{name:40} {len(times):7d} {statistics.median(times):10.1f} "
              f"{percentile(times, 0.99):9.1f} {statistics.fmean(times):9.1f} {cpu:8.1f}")
    print()
    print("the same quality work without the service (feelgrasp quality --jsonl, "
          f"{args.count} lines; CPU time per line):")
    for name, body in KINDS.items():
        if body["op"] != "quality":
            continue
        cmd = [args.feelgrasp, "quality", "--jsonl", "-"]
        if "metrics" in body:
            cmd += ["--metrics", ",".join(body["metrics"])]
        text = (json.dumps(GRASP) + "\n") * args.count
        before = os.times()
        subprocess.run(cmd, input=text, text=True, stdout=subprocess.DEVNULL, check=True)
        after = os.times()
        cpu = (after.children_user + after.children_system
               - before.children_user - before.children_system) * 1e6 / args.count
        print(f"  {name:40} {cpu:9.1f} µs")
    print(f"load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
