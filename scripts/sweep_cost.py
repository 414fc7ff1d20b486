#!/usr/bin/env python3
"""What each point of a kpam2 sweep cost: per point, the trials, the simulated time and the trials'
wall time (each point's timing.jsonl, summed over the trials as the workers ran them), and wall
seconds per simulated second. Writes DIR/cost.md (wall times vary from run to run and machine to
machine; the outcomes beside them are in sweep.md).
Usage: scripts/sweep_cost.py SWEEP_DIR
"""
import json
import os
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    root = sys.argv[1]
    rows = []
    for name in sorted(os.listdir(os.path.join(root, "points"))):
        d = os.path.join(root, "points", name)
        trials = os.path.join(d, "trials.jsonl")
        timing = os.path.join(d, "timing.jsonl")
        if not (os.path.isfile(trials) and os.path.isfile(timing)):
            continue
        sim = {}
        for line in open(trials):
            r = json.loads(line)
            sim[r["id"]] = r.get("sim_time_s") or 0.0
        walls = {}  # the last line per trial (a resumed run may have appended one again)
        for line in open(timing):
            t = json.loads(line)
            if t["id"] in sim:
                walls[t["id"]] = t["wall_s"]
        wall = sum(walls.values())
        total_sim = sum(sim.values())
        rows.append((name, len(sim), total_sim, wall, wall / total_sim if total_sim > 0 else float("nan")))
    out = ["## What each point cost", "",
           "Wall time of the trials (summed over trials, as the workers ran them; it varies from run to run) "
           "per simulated second, on the machine of RUN.md.", "",
           "| point | trials | simulated (s) | trials' wall (s) | wall per simulated s |", "|---|---|---|---|---|"]
    for name, n, s, w, ratio in rows:
        out.append(f"| {name} | {n} | {s:.1f} | {w:.1f} | {ratio:.3f} |")
    open(os.path.join(root, "cost.md"), "w").write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
