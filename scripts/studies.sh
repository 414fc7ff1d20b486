#!/usr/bin/env bash
# The studies beside the paper's tables (scenarios/studies/*.json) → results/studies/<name>/, and
# results/studies/SUMMARY.md: per study the pick's outcomes and the detection's errors (median and
# 95th percentile of peg_keypoint_error_mm / _deg over the trials that got a detection).
# Usage: scripts/studies.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/studies}"
jobs="${KPAM2_JOBS:-2}"
scripts/build.sh kpam2
dirs=()
for s in scenarios/studies/*.json; do
  d="$out/$(basename "$s" .json)"
  echo "studies: $s -> $d"
  build/kpam2 run "$s" --out "$d" -j "$jobs" --overwrite --quiet >/dev/null
  dirs+=("$d")
done
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" scripts/study_summary.py "${dirs[@]}" > "$out/SUMMARY.md"
cat "$out/SUMMARY.md"
