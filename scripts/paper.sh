#!/usr/bin/env bash
# The paper's Tables I and II for every task that exists: runs each scenarios/paper/*.json into
# results/paper/<scenario>/ (trials.jsonl, its own tables, scenario.resolved.json) and builds the
# combined tables in results/paper/ (table.md, table.csv, table.tex), with the command, the
# revision and the wall time in results/paper/RUN.md. Usage: scripts/paper.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/paper}"
jobs="${KPAM2_JOBS:-2}"
scripts/build.sh kpam2
start=$(date +%s)
dirs=()
for s in scenarios/paper/*.json; do
  d="$out/$(basename "$s" .json)"
  echo "paper: $s -> $d"
  build/kpam2 run "$s" --out "$d" -j "$jobs" --overwrite --quiet >/dev/null
  dirs+=("$d")
done
build/kpam2 table "${dirs[@]}" --out "$out" >/dev/null
wall=$(( $(date +%s) - start ))
{
  echo "# Tables I and II, every task"
  echo
  echo "Made by \`scripts/paper.sh $*\` (\`-j $jobs\`) with \`$(build/kpam2 --version | head -n 1)\` in ${wall} s on $(nproc) cores."
  echo "The combined tables are [table.md](table.md) (also .csv, .tex); each scenario's run is in its directory."
} > "$out/RUN.md"
cat "$out/table.md"
echo "paper: ${wall} s; tables in $out/"
