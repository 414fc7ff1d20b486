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

# Sensitivity: the paper peg-hole scenario, every method, at four hole clearances (kpam2 sweep).
echo "studies: peg-hole vs clearance -> $out/peg_hole_clearance"
build/kpam2 sweep scenarios/paper/peg_hole.json --vary /hole/clearance_mm=0.1,0.2,0.5,1.0 \
  --out "$out/peg_hole_clearance" -j "$jobs" --overwrite --quiet --render none >/dev/null
"$py" scripts/plot_sweep.py "$out/peg_hole_clearance" >/dev/null
{
  echo
  echo "## peg_hole_clearance (\`results/studies/peg_hole_clearance\`, \`kpam2 sweep\`)"
  echo
  echo "The paper peg-hole scenario (110 trials per point, the same draws at every point) with the hole's total"
  echo "clearance at 0.1, 0.2 (the paper's), 0.5 and 1 mm; plot: [sweep_hole_clearance_mm.png](peg_hole_clearance/plots/sweep_hole_clearance_mm.png)."
  echo "(What it shows is written by hand below the table when the study is re-made.)"
  echo
  sed -n '/^|/p' "$out/peg_hole_clearance/sweep.md"
} >> "$out/SUMMARY.md"
cat "$out/SUMMARY.md"
