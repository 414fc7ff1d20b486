#!/usr/bin/env bash
# What keyframe rendering adds to a trial's wall time (target: at most 10 %): the smoke scenario
# run single-threaded with --render none and with keyframes (start, first contact, end) of every
# trial, best of three each. Usage: bench/render_overhead.sh [SCENARIO]
set -euo pipefail
cd "$(dirname "$0")/.."
scenario="${1:-scenarios/smoke/peg_hole_short.json}"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
best() {  # mode → best wall time of three runs (s)
  local b=""
  for _ in 1 2 3; do
    local s e
    s=$(date +%s.%N)
    build/kpam2 run "$scenario" --out "$out/$1" --overwrite --quiet -j 1 --render "$1" --render-sample 1000000 >/dev/null
    e=$(date +%s.%N)
    b=$(awk -v s="$s" -v e="$e" -v b="$b" 'BEGIN { t = e - s; if (b == "" || t < b) print t; else print b }')
  done
  echo "$b"
}
none=$(best none)
keys=$(best keyframes)
trials=$(wc -l < "$out/none/trials.jsonl")
frames=$(ls "$out/keyframes/renders" | wc -l)
awk -v n="$none" -v k="$keys" -v t="$trials" -v f="$frames" 'BEGIN {
  printf "render overhead: %d trials, %d keyframes; --render none %.2f s, keyframes %.2f s: +%.1f %% (target <= 10 %%)\n",
         t, f, n, k, 100 * (k - n) / n }'
