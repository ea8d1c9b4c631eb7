#!/usr/bin/env python3
"""Runs a `feelgrasp batch` as Ray tasks, one per shard, then merges them.

Shard i of n runs as a Ray task,

    feelgrasp batch MANIFEST --shard i/n --out OUT/shard_i --resume --jobs J [BATCH ARGS]

and when every shard has finished, `feelgrasp merge OUT/shard_* --out
OUT/all` joins them (docs/batch.md). Two kinds of retry:

- Ray's: each task is submitted with `max_retries` (`--task-retries`), so a
  worker or node that dies mid-shard has the task run again elsewhere;
- the driver's: a shard whose `feelgrasp batch` exits with a failure
  (exit code 1, or a signal) is submitted again, up to `--retries` times.
  Because every attempt passes `--resume`, an attempt carries on where the
  last one stopped and repeats nothing that was complete. Bad input (exit
  code 2) is not retried: it would fail the same way.

Every path must be one the Ray workers see (the same machine, or a shared
file system on a cluster). With no `--address` the driver starts a local
Ray instance (`ray.init()`); `--address auto` joins a running cluster.

    target/ray-venv/bin/python cluster/ray/driver.py manifest.txt --out results \\
        --shards 8 --feelgrasp target/release/feelgrasp -- --goal hold --top 5

Prints a JSON summary (shards, attempts, the merge's output) and exits 0
when the merge succeeded, 2 on bad input, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

# No usage statistics sent from a driver that may run without a network.
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import ray  # noqa: E402

BAD_INPUT = 2


def shard_command(binary, manifest, out, index, count, jobs, extra):
    """The command line of shard `index` of `count`."""
    return [
        binary, "batch", str(manifest), "--shard", f"{index}/{count}",
        "--out", str(Path(out) / f"shard_{index}"), "--resume", "--jobs", str(jobs),
        *extra,
    ]


def run_shard(command):
    """Runs one shard's command; its exit code and the end of its errors."""
    done = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    return {"code": done.returncode, "stderr": done.stderr[-2000:]}


def run(manifest, out, shards, binary, jobs=1, retries=2, task_retries=3, extra=(), log=print):
    """Runs the shards as Ray tasks (Ray must be initialised), retrying
    failed ones, then merges them into `out/all`. A summary dict."""
    # The workers need not share the driver's working folder.
    out, manifest = Path(out).resolve(), Path(manifest).resolve()
    if os.sep in binary:
        binary = str(Path(binary).resolve())
    out.mkdir(parents=True, exist_ok=True)
    # The workers cannot import this file: send the task's code itself.
    if __name__ != "__main__":
        ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    task = ray.remote(num_cpus=jobs, max_retries=task_retries)(run_shard)
    attempts = {i: 0 for i in range(shards)}
    results = {}
    pending = {}

    def submit(i):
        attempts[i] += 1
        command = shard_command(binary, manifest, out, i, shards, jobs, list(extra))
        pending[task.remote(command)] = i

    for i in range(shards):
        submit(i)
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        i = pending.pop(ready[0])
        try:
            r = ray.get(ready[0])
        except ray.exceptions.RayError as e:  # the task failed past Ray's retries
            r = {"code": None, "stderr": str(e)}
        if r["code"] == 0:
            results[i] = r
            log(f"shard {i}/{shards}: done (attempt {attempts[i]})")
        elif r["code"] == BAD_INPUT:
            results[i] = r
            log(f"shard {i}/{shards}: bad input, not retried: {r['stderr'].strip()}")
        elif attempts[i] <= retries:
            log(f"shard {i}/{shards}: failed (exit {r['code']}), retrying with --resume")
            submit(i)
        else:
            results[i] = r
            log(f"shard {i}/{shards}: failed {attempts[i]} times: {r['stderr'].strip()}")
    summary = {
        "shards": shards,
        "attempts": [attempts[i] for i in range(shards)],
        "codes": [results[i]["code"] for i in range(shards)],
        "merged": None,
    }
    if all(results[i]["code"] == 0 for i in range(shards)):
        merged = out / "all"
        inputs = [str(out / f"shard_{i}") for i in range(shards)]
        done = subprocess.run([binary, "merge", *inputs, "--out", str(merged)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        summary["merge_code"] = done.returncode
        if done.returncode == 0:
            summary["merged"] = str(merged)
        else:
            log(f"merge failed: {done.stderr.strip()}")
    return summary


def exit_code(summary):
    """0 when merged; 2 when a shard or the merge refused its input; else 1."""
    if summary["merged"]:
        return 0
    if BAD_INPUT in summary["codes"] or summary.get("merge_code") == BAD_INPUT:
        return BAD_INPUT
    return 1


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("manifest", help="the batch's manifest (or folder of meshes)")
    p.add_argument("--out", required=True, help="shards go in OUT/shard_i, the merge in OUT/all")
    p.add_argument("--shards", type=int, required=True, help="how many shards (Ray tasks)")
    p.add_argument("--feelgrasp", default=os.environ.get("FEELGRASP", "feelgrasp"),
                   help="the feelgrasp binary [FEELGRASP, else feelgrasp on the PATH]")
    p.add_argument("--jobs", type=int, default=1, help="threads (and Ray CPUs) per shard")
    p.add_argument("--retries", type=int, default=2,
                   help="times the driver submits a failed shard again")
    p.add_argument("--task-retries", type=int, default=3,
                   help="Ray's max_retries of each task (a worker that died)")
    p.add_argument("--address", help="a Ray cluster to join (e.g. auto) [a local instance]")
    p.add_argument("--num-cpus", type=int, help="CPUs of the local instance [every core]")
    p.epilog = "Arguments after -- go to every `feelgrasp batch` (e.g. -- --goal hold --top 5)."
    argv = list(sys.argv[1:] if argv is None else argv)
    extra = argv[argv.index("--") + 1:] if "--" in argv else []
    args = p.parse_args(argv[:argv.index("--")] if "--" in argv else argv)
    for name in ("shards", "jobs"):
        if getattr(args, name) < 1:
            p.error(f"--{name} must be at least 1")
    if args.retries < 0 or args.task_retries < 0:
        p.error("--retries and --task-retries must not be negative")
    if not Path(args.manifest).exists():
        p.error(f"{args.manifest}: no such manifest or folder")
    merged = Path(args.out) / "all"
    if merged.exists() and any(merged.iterdir()):
        p.error(f"--out {args.out}: {merged} holds a merge already; remove it or choose another --out "
                "(the shards' folders resume)")
    local = {} if args.address else {"num_cpus": args.num_cpus}
    ray.init(address=args.address, include_dashboard=False, log_to_driver=False, **local)
    try:
        summary = run(args.manifest, args.out, args.shards, args.feelgrasp, jobs=args.jobs,
                      retries=args.retries, task_retries=args.task_retries,
                      extra=extra, log=lambda m: print(m, file=sys.stderr))
    finally:
        ray.shutdown()
    print(json.dumps(summary))
    return exit_code(summary)


if __name__ == "__main__":
    sys.exit(main())
