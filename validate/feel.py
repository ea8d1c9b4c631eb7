"""Execute feel grasps, export the executed ones and judge them in MuJoCo
(docs/validation.md, "Executed feel grasps").

    python validate/feel.py --objects builtin:sphere --grasps 3 --out target/v-feel
    python validate/feel.py --builtins --manifest --grasps 4 --out target/v-feel

For each object it runs ``feelgrasp feel OBJ --grasps N --out`` (each grasp
planned, then executed against the mesh: guarded closing, the force servo
on the taxels; docs/feel.md), ``feelgrasp export mjcf DIR/executed.json``
(the grasps as executed: the reached angles, the contacts made, the servo's
torques) and simulates every executed grasp for ``feel`` with
validate/simulate.py, the judge of the planned grasps: the object moves
under 2 mm and turns under 5 deg, and every link that made a contact
touches it. ``results.json`` and ``summary.md`` hold per object the grasps
executed, passed and the failures by reason, and the equilibrium test's
verdict (feel::equilibrium) against the simulation's.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import batch  # noqa: E402
import simulate  # noqa: E402

TIMEOUT = 900


def failure_kind(reason: str) -> str:
    """A MuJoCo failure's class, for the tables."""
    if reason.startswith("closing moved"):
        return "object moved"
    if reason.startswith("planned links not touching"):
        return "contact lost"
    if reason.startswith("scene error"):
        return "scene error"
    return reason


def feel_object(binary: str, obj: str, name: str, grasps: int, out: Path,
                hand: str = "pamh") -> dict:
    """Executes, exports and simulates the feel grasps of one object."""
    work = out / name
    felt, scenes = work / "feel", work / "scenes"
    record = {"object": obj, "name": name, "hand": hand, "steps": grasps, "rows": [],
              "left_out": []}
    t = time.time()
    try:
        p = batch.run([binary, "feel", obj, "--hand", hand, "--grasps", str(grasps),
                       "--no-timings", "--out", str(felt)], TIMEOUT)
    except subprocess.TimeoutExpired:
        record["status"] = "feel timed out"
        return record
    record["feel_seconds"] = time.time() - t
    if p.returncode != 0:
        record["status"] = "feel failed"
        record["error"] = p.stderr.strip()[-500:]
        return record
    executed = json.loads((felt / "executed.json").read_text())
    record["left_out"] = executed["left_out"]
    record["status"] = "executed"
    if not executed["grasps"]:
        return record
    e = batch.run([binary, "export", "mjcf", str(felt / "executed.json"), "--out",
                   str(scenes)], TIMEOUT)
    if e.returncode != 0:
        record["status"] = "export failed"
        record["error"] = e.stderr.strip()[-500:]
        return record
    for g in executed["grasps"]:
        scene = scenes / f"grasp_{g['rank']}.json"
        eq = g.get("equilibrium") or {}
        row = {"step": g["rank"], "equilibrium": eq.get("passed"),
               "equilibrium_reason": eq.get("reason"),
               "contacts": [c["link"] for c in g["contacts"]],
               "net_force": g["net_force"]}
        try:
            r = simulate.run_grasp(scene, "feel")
            row.update(passed=r.passed, reason=r.reason, closing_move=r.closing.move,
                       closing_turn=r.closing.turn, touching=r.touching)
        except simulate.SceneError as err:
            row.update(passed=False, reason=f"scene error: {err}")
        record["rows"].append(row)
    return record


def summarise(records: list[dict]) -> dict:
    """Totals: steps, executed, passed, failures and left-outs by reason, and
    the equilibrium test against MuJoCo."""
    rows = [row for r in records for row in r["rows"]]
    left = [lo for r in records for lo in r["left_out"]]
    confusion = Counter(
        ("balances" if row["equilibrium"] else "does not balance",
         "pass" if row["passed"] else "fail")
        for row in rows)
    return {
        "objects": len(records),
        "objects_executed": sum(1 for r in records if r["rows"]),
        "steps": sum(r["steps"] for r in records if r.get("status") == "executed"),
        "executed": len(rows),
        "passed": sum(row["passed"] for row in rows),
        "failures": dict(Counter(failure_kind(row["reason"]) for row in rows
                                 if not row["passed"])),
        "left_out": dict(Counter(lo["kind"] for lo in left)),
        "equilibrium_vs_mujoco": {f"{a}, {b}": n for (a, b), n in sorted(confusion.items())},
        "not_run": [f"{r['name']}: {r['status']}" for r in records
                    if r.get("status") != "executed"],
    }


def markdown(records: list[dict], s: dict) -> str:
    def pct(a, b):
        return f"{a}/{b} ({100 * a / b:.0f} %)" if b else "0/0"
    lines = ["| objects executed | steps | executed | passed in MuJoCo |",
             "| --- | --- | --- | --- |",
             f"| {s['objects_executed']}/{s['objects']} | {s['steps']} | {s['executed']} | "
             f"{pct(s['passed'], s['executed'])} |", ""]
    lines += ["| failed in MuJoCo | grasps |", "| --- | --- |"]
    lines += [f"| {k} | {n} |" for k, n in sorted(s["failures"].items())] or ["| none | 0 |"]
    lines += ["", "| left out (execution failed) | steps |", "| --- | --- |"]
    lines += [f"| {k} | {n} |" for k, n in sorted(s["left_out"].items())] or ["| none | 0 |"]
    lines += ["", "| equilibrium test, MuJoCo | grasps |", "| --- | --- |"]
    lines += [f"| {k} | {n} |" for k, n in s["equilibrium_vs_mujoco"].items()]
    lines += ["", "| object | executed | passed | failures | left out |",
              "| --- | --- | --- | --- | --- |"]
    for r in records:
        fails = "; ".join(f"#{row['step']}: {row['reason']}" for row in r["rows"]
                          if not row["passed"])
        left = "; ".join(f"#{lo['step']}: {lo['reason']}" for lo in r["left_out"])
        if r.get("status") != "executed":
            left = r.get("error") or r.get("status", "")
        lines.append(f"| {r['name']} | {len(r['rows'])} | "
                     f"{sum(row['passed'] for row in r['rows'])} | {fails} | {left} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", nargs="*", default=[], help="meshes or builtin:NAME")
    ap.add_argument("--builtins", action="store_true", help="add every built-in object")
    ap.add_argument("--manifest", action="store_true",
                    help="add the objects of validate/objects.json")
    ap.add_argument("--only", nargs="*", help="of the manifest, only these names")
    ap.add_argument("--grasps", type=int, default=4, help="feel grasps per object")
    ap.add_argument("--hand", default="pamh")
    ap.add_argument("--out", required=True, help="work folder; results.json and summary.md go here")
    ap.add_argument("--feelgrasp", help="the feelgrasp binary (default: target/release/feelgrasp)")
    args = ap.parse_args(argv)
    if args.builtins:
        args.objects += [f"builtin:{n}" for n in batch.BUILTINS]
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        print(f"feel: --out {out}: exists and is not a folder", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    binary = batch.feelgrasp_binary(args.feelgrasp)
    if not Path(binary).is_file():
        print(f"feel: {binary}: no such binary (cargo build --release)", file=sys.stderr)
        return 2
    objs = batch.object_list(args)
    if not objs:
        print("feel: no objects (--objects, --builtins or --manifest)", file=sys.stderr)
        return 2
    records = []
    for obj, name in objs:
        t = time.time()
        records.append(feel_object(binary, obj, name, args.grasps, out, args.hand))
        print(f"{name}: {time.time() - t:.1f} s", file=sys.stderr)
    s = summarise(records)
    (out / "results.json").write_text(json.dumps({"summary": s, "objects": records}, indent=1))
    md = markdown(records, s)
    (out / "summary.md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
