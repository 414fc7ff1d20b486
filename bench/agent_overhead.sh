#!/usr/bin/env bash
# What an external agent costs per control step (1 kHz): the smoke peg-hole scenario's trials run
# with the built-in closed loop, the same agent behind the plug-in ABI
# (build/agents/libkpam2_insertion_plugin.so) and the Python spiral search over the process
# protocol (examples/agents/spiral_search; binary frames, and JSON lines as python_json), single-threaded, --render none. Per method: the
# control steps (simulated time / 1 ms), the wall time per step, and the harness's share of it
# (wall minus the time inside World::Step, from timing.jsonl) — for the Python agent that share
# includes its own work. Target: a 1 kHz Python agent's wall time per step at most 2x the
# built-in's.
# Usage: bench/agent_overhead.sh [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-3}"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
plugin="$PWD/build/agents/libkpam2_insertion_plugin.so"
[ -f "$plugin" ] || { echo "agent_overhead: build the plug-in first (scripts/build.sh)"; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$py" - scenarios/smoke/peg_hole_short.json "$out/s.json" "$plugin" "$py" "$PWD/examples/agents/spiral_search/spiral_agent.py" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
n = j["methods"][0]["trials"]
j["name"] = "agent_overhead"
j["methods"] = [{"name": "closed_loop", "trials": n},
                {"name": "plugin", "trials": n, "agent": {"plugin": sys.argv[3]}},
                {"name": "python", "trials": n, "agent": {"command": [sys.argv[4], sys.argv[5]]}},
                {"name": "python_json", "trials": n, "agent": {"command": [sys.argv[4], sys.argv[5], "--json"]}}]
json.dump(j, open(sys.argv[2], "w"))
PY
for r in $(seq "$rounds"); do
  build/kpam2 run "$out/s.json" --out "$out/r$r" --quiet --render none -j 1 >/dev/null
done
"$py" - "$out" "$rounds" <<'PY'
import json, sys
out, rounds = sys.argv[1], int(sys.argv[2])
best = {}
for r in range(1, rounds + 1):
    sim = {json.loads(l)["id"]: json.loads(l)["sim_time_s"] for l in open(f"{out}/r{r}/trials.jsonl")}
    acc = {}
    for l in open(f"{out}/r{r}/timing.jsonl"):
        t = json.loads(l)
        m = t["id"].split("/")[0]
        a = acc.setdefault(m, [0.0, 0.0, 0])
        a[0] += t["wall_s"]; a[1] += t["wall_s"] - t["physics_wall_s"]; a[2] += round(sim[t["id"]] / 0.001)
    for m, (w, h, n) in acc.items():
        per = (w / n * 1e6, h / n * 1e6, n)
        if m not in best or per[0] < best[m][0]:
            best[m] = per
for m in ("closed_loop", "plugin", "python", "python_json"):
    w, h, n = best[m]
    print(f"agent_overhead: {m:12s} {n:6d} steps, {w:6.1f} us/step wall, {h:6.1f} us/step outside World::Step")
ratio = best["python"][0] / best["closed_loop"][0]
print(f"agent_overhead: the Python agent's wall per step is {ratio:.2f}x the built-in's (target <= 2x; binary framing)")
print(f"agent_overhead: with the JSON framing {best['python_json'][0] / best['closed_loop'][0]:.2f}x")
PY
