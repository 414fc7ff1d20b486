#!/usr/bin/env bash
# Steps per second of each physics engine on the same trials, in one sitting (issue 21): runs a
# scenario's first TRIALS closed-loop trials (default 3; -j 1, --render none, logged every 10 steps) on Bullet and
# then on MuJoCo, and prints per engine the world steps (simulated time / the step), the trials'
# steps per wall-clock second, the engine's own (its step alone: physics_wall_s of timing.jsonl),
# and the share of the simulated time after the first contact (the logs' true contact force).
# Both engines run the same draws with the same agent, so what differs is the engine's cost on
# the trajectory it produces (a trial that ends early on one engine has fewer steps there).
# Usage: bench/engine_steps.sh [SCENARIO] [TRIALS]   (default the paper peg-hole scenario)
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-scenarios/paper/peg_hole.json}"
trials="${2:-3}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for engine in bullet mujoco; do
  python3 - "$scenario" "$out/$engine.json" "$trials" "$engine" <<'PY'
import json, os, sys
src, dst, n, engine = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
s = json.load(open(src))
s["methods"] = [dict(m, trials=min(n, m.get("trials", n))) for m in s["methods"] if m["name"] == "closed_loop"]
s.setdefault("sim", {})["engine"] = engine
base = os.path.dirname(os.path.abspath(src))
for inst in s.get("instances", []):
    for k in ("mesh", "keypoints"):
        if k in inst and not os.path.isabs(inst[k]):
            inst[k] = os.path.join(base, inst[k])
json.dump(s, open(dst, "w"))
PY
  build/kpam2 run "$out/$engine.json" --out "$out/$engine" --quiet --render none -j 1 --log all --log-every 10 >/dev/null
done
python3 - "$out" "$scenario" "$trials" <<'PY'
import csv, json, os, sys
out, scenario, n = sys.argv[1], sys.argv[2], sys.argv[3]
print(f"{scenario}: the first {n} closed-loop trials on each engine, -j 1, one sitting")
print(f"{'engine':8} {'steps':>8} {'trial steps/s':>14} {'engine steps/s':>15} {'in contact':>11}  outcomes")
for engine in ("bullet", "mujoco"):
    run = os.path.join(out, engine)
    dt = json.load(open(run + "/scenario.resolved.json"))["sim"]["time_step_s"]
    recs = {}
    for l in open(run + "/trials.jsonl"):
        r = json.loads(l)
        recs[r["id"]] = r
    steps = wall = phys = contact_steps = 0
    for l in open(run + "/timing.jsonl"):
        t = json.loads(l)
        r = recs[t["id"]]
        k = round(r["sim_time_s"] / dt)
        steps += k
        wall += t["wall_s"]
        phys += t["physics_wall_s"]
        log = os.path.join(run, "logs", t["id"].replace("/", "_") + ".csv")
        first = None
        for row in csv.DictReader(open(log)):
            if float(row["true_contact_N"]) > 0:
                first = float(row["t_s"])
                break
        if first is not None:
            contact_steps += k - round(first / dt)
    outcomes = " ".join("ok" if recs[i]["success"] else recs[i]["failure"] for i in sorted(recs))
    print(f"{engine:8} {steps:8d} {steps / wall:14.0f} {steps / phys:15.0f} {contact_steps / steps:10.0%}  {outcomes}")
PY
