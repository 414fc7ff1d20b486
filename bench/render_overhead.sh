#!/usr/bin/env bash
# What keyframe rendering adds to a trial's wall time (target: at most 10 %): the smoke scenario
# run single-threaded with --render none and with keyframes (start, first contact, end) of every
# trial, the two modes alternating, best of ROUNDS (default 5) each. Also the CPU time (user +
# sys, all threads) each mode takes, best of the same runs: less sensitive to other load on the
# machine than the wall time, but blind to work moved onto another core (the PNG encoding).
# Usage: bench/render_overhead.sh [SCENARIO] [ROUNDS]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-scenarios/smoke/peg_hole_short.json}"
rounds="${2:-5}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {  # mode → "wall cpu" of one run (s)
  /usr/bin/time -f "%e %U %S" -o "$out/time" \
    build/kpam2 run "$scenario" --out "$out/$1" --overwrite --quiet -j 1 --render "$1" --render-sample 1000000 >/dev/null
  awk '{ printf "%s %.2f\n", $1, $2 + $3 }' "$out/time"
}
best_wall_none="" best_cpu_none="" best_wall_keys="" best_cpu_keys=""
min() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "" || b < a) print b; else print a }'; }
for _ in $(seq "$rounds"); do
  read -r w c < <(run none)
  best_wall_none=$(min "$best_wall_none" "$w"); best_cpu_none=$(min "$best_cpu_none" "$c")
  read -r w c < <(run keyframes)
  best_wall_keys=$(min "$best_wall_keys" "$w"); best_cpu_keys=$(min "$best_cpu_keys" "$c")
done
trials=$(wc -l < "$out/none/trials.jsonl")
frames=$(ls "$out/keyframes/renders" | wc -l)
awk -v n="$best_wall_none" -v k="$best_wall_keys" -v cn="$best_cpu_none" -v ck="$best_cpu_keys" -v t="$trials" -v f="$frames" 'BEGIN {
  printf "render overhead: %d trials, %d keyframes; --render none %.2f s, keyframes %.2f s: +%.1f %% (target <= 10 %%); CPU %.2f s vs %.2f s: +%.1f %%\n",
         t, f, n, k, 100 * (k - n) / n, cn, ck, 100 * (ck - cn) / cn }'
