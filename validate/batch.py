"""Plan, export and simulate many objects; summarise the success rates and
the planner's verdicts against the simulation's (docs/validation.md).

    python validate/batch.py --objects builtin:vase builtin:mug --out target/validation
    python validate/batch.py --manifest --out target/validation      # the full set
    python validate/batch.py --builtins --manifest --hand barrett_like --out target/v-barrett

For each object and each goal (``feel``, ``hold``) it runs ``feelgrasp plan
--goal G --top T --out``, ``feelgrasp export mjcf`` and then simulates every
grasp twice: for its planned goal (the success rate) and for the other goal
(the confusion table compares the planner's verdict for that goal,
``goal_forces`` in the plan, with the simulation's).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import simulate  # noqa: E402

GOALS = ("feel", "hold")
BUILTINS = ("vase", "torus", "mug", "bottle", "box", "sphere")
PLAN_TIMEOUT = 600


def feelgrasp_binary(given: str | None) -> str:
    if given:
        return given
    env = os.environ.get("FEELGRASP")
    if env:
        return env
    return str(HERE.parent / "target" / "release" / "feelgrasp")


def run(cmd: list[str], timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def plan_and_export(binary: str, obj: str, goal: str, top: int, work: Path,
                    hand: str = "pamh") -> dict:
    """Plans ``obj`` for ``goal`` with ``hand`` and exports its grasps; the plan's summary."""
    plan_dir, scene_dir = work / "plan", work / "scenes"
    t = time.time()
    try:
        p = run([binary, "plan", obj, "--hand", hand, "--goal", goal, "--top", str(top),
                 "--no-timings", "--out", str(plan_dir)], PLAN_TIMEOUT)
    except subprocess.TimeoutExpired:
        return {"status": "plan timed out", "grasps": 0}
    seconds = time.time() - t
    if p.returncode != 0:
        return {"status": "plan failed", "error": p.stderr.strip()[-500:], "grasps": 0}
    plan = json.loads((plan_dir / "plan.json").read_text())
    out = {"status": "planned", "grasps": len(plan["grasps"]), "plan_seconds": seconds,
           "empty_because": plan["report"].get("empty_because"), "mass": plan["object"]["mass"]}
    if not plan["grasps"]:
        out["status"] = "no grasp"
        return out
    e = run([binary, "export", "mjcf", str(plan_dir), "--out", str(scene_dir)], PLAN_TIMEOUT)
    if e.returncode != 0:
        out["status"] = "export failed"
        out["error"] = e.stderr.strip()[-500:]
        return out
    out["verdicts"] = {g["rank"]: {k: v["passed"] for k, v in g["goal_forces"].items()}
                       for g in plan["grasps"]}
    return out


def validate_object(binary: str, obj: str, name: str, top: int, out: Path,
                    hand: str = "pamh") -> dict:
    """Every goal's plan and simulations of one object."""
    record = {"object": obj, "name": name, "hand": hand, "goals": {}}
    for goal in GOALS:
        work = out / name / goal
        summary = plan_and_export(binary, obj, goal, top, work, hand)
        rows = []
        for rank in range(1, summary.get("grasps", 0) + 1):
            if "verdicts" not in summary:
                break
            scene = work / "scenes" / f"grasp_{rank}.json"
            for judged in GOALS:
                try:
                    r = simulate.run_grasp(scene, judged)
                    sim = {"passed": r.passed, "reason": r.reason,
                           "closing_move": r.closing.move, "closing_turn": r.closing.turn,
                           "touching": r.touching, "planned_links": r.planned_links,
                           "directions": r.directions}
                except simulate.SceneError as err:
                    sim = {"passed": False, "reason": f"scene error: {err}"}
                rows.append({"rank": rank, "judged": judged,
                             "planner": summary["verdicts"][rank][judged], **sim})
        summary["rows"] = rows
        summary.pop("verdicts", None)
        record["goals"][goal] = summary
    return record


def summarise(records: list[dict]) -> dict:
    """Success rates of the top-1 and top-5 grasps per goal, and the
    confusion table of the planner's verdict against the simulation's."""
    s = {}
    for goal in GOALS:
        planned = [r["goals"][goal] for r in records if r["goals"][goal].get("rows")]
        own = [[row for row in p["rows"] if row["judged"] == goal] for p in planned]
        top1 = [rows[0]["passed"] for rows in own if rows]
        top5 = [row["passed"] for rows in own for row in rows if row["rank"] <= 5]
        s[goal] = {
            "objects": len(records),
            "objects_with_grasps": len(planned),
            "top1_passed": sum(top1), "top1_total": len(top1),
            "top5_passed": sum(top5), "top5_total": len(top5),
        }
    confusion = {}
    for judged in GOALS:
        table = {"planner_yes_sim_pass": 0, "planner_yes_sim_fail": 0,
                 "planner_no_sim_pass": 0, "planner_no_sim_fail": 0}
        for r in records:
            for g in r["goals"].values():
                for row in g.get("rows", []):
                    if row["judged"] != judged:
                        continue
                    key = ("planner_yes" if row["planner"] else "planner_no") + \
                          ("_sim_pass" if row["passed"] else "_sim_fail")
                    table[key] += 1
        confusion[judged] = table
    return {"success": s, "confusion": confusion}


def pct(a: int, b: int) -> str:
    return f"{a}/{b} ({100.0 * a / b:.0f} %)" if b else "-"


def markdown(records: list[dict], summary: dict) -> str:
    lines = ["| goal | objects with grasps | top-1 passed | top-5 passed |",
             "| --- | --- | --- | --- |"]
    for goal, v in summary["success"].items():
        lines.append(f"| {goal} | {v['objects_with_grasps']}/{v['objects']} | "
                     f"{pct(v['top1_passed'], v['top1_total'])} | "
                     f"{pct(v['top5_passed'], v['top5_total'])} |")
    lines += ["", "| judged for | planner yes, sim pass | planner yes, sim fail | "
              "planner no, sim pass | planner no, sim fail |", "| --- | --- | --- | --- | --- |"]
    for judged, t in summary["confusion"].items():
        lines.append(f"| {judged} | {t['planner_yes_sim_pass']} | {t['planner_yes_sim_fail']} | "
                     f"{t['planner_no_sim_pass']} | {t['planner_no_sim_fail']} |")
    lines += ["", "| object | goal | grasps | top-1 | passed of top-5 | first failure |",
              "| --- | --- | --- | --- | --- | --- |"]
    for r in records:
        for goal, g in r["goals"].items():
            own = [row for row in g.get("rows", []) if row["judged"] == goal]
            first_fail = next((f"#{row['rank']}: {row['reason']}" for row in own
                               if not row["passed"]), "")
            if not own:
                first_fail = g.get("empty_because") or g.get("error") or g["status"]
            top1 = ("pass" if own[0]["passed"] else "fail") if own else "-"
            n5 = sum(row["passed"] for row in own if row["rank"] <= 5)
            lines.append(f"| {r['name']} | {goal} | {g.get('grasps', 0)} | {top1} | "
                         f"{n5}/{min(5, len(own))} | {first_fail} |")
    return "\n".join(lines) + "\n"


def object_list(args) -> list[tuple[str, str]]:
    objs = [(o, o.replace("builtin:", "").replace("/", "_")) for o in args.objects]
    if args.manifest:
        import objects  # validate/objects.py
        for entry in objects.prepare(Path(args.out) / "objects"):
            if args.only and entry["name"] not in args.only:
                continue
            path = entry.get("path") or entry.get("file")
            objs.append((str(path), entry["name"]))
    return objs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--objects", nargs="*", default=[],
                    help="meshes or builtin:NAME (default with --builtins: every built-in)")
    ap.add_argument("--builtins", action="store_true", help="add every built-in object")
    ap.add_argument("--manifest", action="store_true", help="add the objects of validate/objects.json")
    ap.add_argument("--only", nargs="*", help="of the manifest, only these names")
    ap.add_argument("--top", type=int, default=5)
    ap.add_argument("--hand", default="pamh",
                    help="the hand to plan with: pamh, barrett_like or a URDF file (default pamh)")
    ap.add_argument("--out", required=True, help="work folder; results.json and summary.md go here")
    ap.add_argument("--feelgrasp", help="the feelgrasp binary (default: target/release/feelgrasp)")
    ap.add_argument("--require-top1", action="store_true",
                    help="exit 1 unless every object has grasps for every goal and each rank-1 "
                         "grasp passes its goal in simulation (the CI check)")
    args = ap.parse_args(argv)
    if args.builtins:
        args.objects += [f"builtin:{n}" for n in BUILTINS]
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        print(f"batch: --out {out}: exists and is not a folder", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    binary = feelgrasp_binary(args.feelgrasp)
    if not Path(binary).is_file():
        print(f"batch: {binary}: no such binary (cargo build --release)", file=sys.stderr)
        return 2
    objs = object_list(args)
    if not objs:
        print("batch: no objects (--objects, --builtins or --manifest)", file=sys.stderr)
        return 2
    records = []
    for obj, name in objs:
        t = time.time()
        records.append(validate_object(binary, obj, name, args.top, out, args.hand))
        print(f"{name}: {time.time() - t:.1f} s", file=sys.stderr)
    summary = summarise(records)
    (out / "results.json").write_text(json.dumps({"summary": summary, "objects": records},
                                                 indent=1))
    md = markdown(records, summary)
    (out / "summary.md").write_text(md)
    print(md)
    if args.require_top1:
        bad = []
        for r in records:
            for goal, g in r["goals"].items():
                own = [row for row in g.get("rows", []) if row["judged"] == goal]
                if not own:
                    bad.append(f"{r['name']} {goal}: no grasp ({g['status']})")
                elif not own[0]["passed"]:
                    bad.append(f"{r['name']} {goal}: rank 1 failed: {own[0]['reason']}")
        for b in bad:
            print(f"batch: {b}", file=sys.stderr)
        if bad:
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
