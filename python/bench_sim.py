"""The simulation benchmark of docs/BENCHMARKS.md: every plan of a directory of instances (the
authors' hard instances: 7 and 8 objects) by the default planner, simulated in MuJoCo, without
and with wall checks.

    python python/bench_sim.py target/authors --objects 7,8 [--iterations N] [--out FILE.json]

Needs the package with its sim extra (pip install "./python[sim]"). Plans are made with an
iteration budget (the same plans on every machine); the simulation's speed is reported as
simulated seconds per wall second (one core, no video).
"""

import argparse
import json
import pathlib
import statistics
import sys
import time

import msmcts
import msmcts.sim as sim


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("instances", type=pathlib.Path)
    p.add_argument("--objects", default="7,8", help="object counts to keep (7,8: the hard level)")
    p.add_argument("--iterations", type=int, default=20_000)
    p.add_argument("--limit", type=int, default=None, help="only the first N instances")
    p.add_argument("--out", type=pathlib.Path, default=None)
    p.add_argument(
        "--walls-solvable",
        action="store_true",
        help="keep only the instances that stay solvable with walls checked",
    )
    a = p.parse_args()
    counts = {int(c) for c in a.objects.split(",")}
    files = sorted(a.instances.glob("*.json"), key=lambda f: (len(f.stem), f.stem))
    cases = []
    for f in files:
        inst = json.loads(f.read_text())
        if len(inst["objects"]) in counts:
            if a.walls_solvable:
                probe = msmcts.plan(inst, check_walls=True, iterations=1, time_limit=None)
                if not probe["solved"] and "wall" in probe.get("reason", ""):
                    continue
            cases.append((f.name, inst))
    if a.limit:
        cases = cases[: a.limit]
    rows = []
    t0 = time.perf_counter()
    for name, inst in cases:
        row = {"instance": name, "objects": len(inst["objects"])}
        for walls in (False, True):
            key = "walls" if walls else "free"
            plan = msmcts.plan(inst, seed=0, iterations=a.iterations, time_limit=None, check_walls=walls)
            if not plan["solved"]:
                row[key] = {"solved": False, "reason": plan["reason"]}
                continue
            rep = sim.run(inst, plan, progress=False, check_walls=walls)
            row[key] = {
                "solved": True,
                "steps": len(plan["actions"]),
                "collisions": sum(len(x["collisions"]) for x in rep["actions"]),
                "wall_contacts": rep["wall_contacts"],
                "actions_with_wall_contacts": sum(bool(x["wall_contacts"]) for x in rep["actions"]),
                "disturbed": sum(len(x["disturbed"]) for x in rep["actions"]),
                "grasp_missed": sum(x["grasp_missed"] for x in rep["actions"]),
                "max_final_error": rep["max_final_error"],
                "max_final_angle_error": rep["max_final_angle_error"],
                "max_tracking_error": max((x["max_tracking_error"] for x in rep["actions"]), default=0.0),
                "sim_time_s": rep["sim_time_s"],
                "wall_time_s": rep["wall_time_s"],
                "cpu_time_s": rep["cpu_time_s"],
                "ok": rep["ok"],
            }
        rows.append(row)
        if a.out:  # partial results survive an interrupted run
            a.out.write_text(json.dumps({"rows": rows}, indent=1) + "\n")
        f, w = row["free"], row["walls"]
        print(
            f"{name}: free {f.get('collisions')} coll, {f.get('wall_contacts')} wall, err "
            f"{f.get('max_final_error', float('nan')):.4f}; walls "
            + (f"{w['wall_contacts']} wall, ok {w['ok']}" if w["solved"] else "unsolvable"),
            file=sys.stderr,
            flush=True,
        )
    wall = time.perf_counter() - t0

    def summary(key):
        solved = [r[key] for r in rows if r[key]["solved"]]
        if not solved:
            return {"instances": len(rows), "solved": 0}
        return {
            "instances": len(rows),
            "solved": len(solved),
            "collisions": sum(s["collisions"] for s in solved),
            "plans_with_collisions": sum(s["collisions"] > 0 for s in solved),
            "wall_contacts": sum(s["wall_contacts"] for s in solved),
            "plans_with_wall_contacts": sum(s["wall_contacts"] > 0 for s in solved),
            "actions_with_wall_contacts": sum(s["actions_with_wall_contacts"] for s in solved),
            "actions": sum(s["steps"] for s in solved),
            "disturbed": sum(s["disturbed"] for s in solved),
            "grasp_missed": sum(s["grasp_missed"] for s in solved),
            "max_final_error": max(s["max_final_error"] for s in solved),
            "mean_final_error_max": statistics.mean(s["max_final_error"] for s in solved),
            "max_final_angle_error": max(s.get("max_final_angle_error", 0.0) for s in solved),
            "max_tracking_error": max(s["max_tracking_error"] for s in solved),
            "ok": sum(s["ok"] for s in solved),
            "sim_s_per_wall_s": sum(s["sim_time_s"] for s in solved) / sum(s["wall_time_s"] for s in solved),
            "sim_s_per_cpu_s": sum(s["sim_time_s"] for s in solved)
            / sum(s.get("cpu_time_s", s["wall_time_s"]) for s in solved),
            "sim_time_s_mean": statistics.mean(s["sim_time_s"] for s in solved),
        }

    out = {
        "iterations": a.iterations,
        "planner": msmcts.DEFAULT_PLANNER,
        "wall_time_s": wall,
        "free": summary("free"),
        "walls": summary("walls"),
        "rows": rows,
    }
    text = json.dumps({k: v for k, v in out.items() if k != "rows"}, indent=2)
    print(text)
    if a.out:
        a.out.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
