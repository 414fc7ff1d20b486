#!/usr/bin/env bash
# The paper's Tables I and II for every task that exists: runs each scenarios/paper/*.json into
# results/paper/<scenario>/ (trials.jsonl, its own tables, scenario.resolved.json) and builds the
# combined tables in results/paper/ (table.md, table.csv, table.tex), a gallery per scenario, the
# plots and report.html, with the command, the revision and the wall time in results/paper/RUN.md.
# Usage: scripts/paper.sh [OUT_DIR]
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
  build/kpam2 run "$s" --out "$d" -j "$jobs" --overwrite --quiet --log closed_loop/0,closed_loop/1,closed_loop/2,closed_loop/3 \
    --log-every 5 >/dev/null
  build/kpam2 gallery "$s" --out "$out/gallery/$(basename "$s" .json)" >/dev/null
  dirs+=("$d")
done
build/kpam2 table "${dirs[@]}" --out "$out" >/dev/null
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" scripts/plot_results.py "${dirs[@]}" --out "$out/plots" >/dev/null
build/kpam2 report "$out" >/dev/null
wall=$(( $(date +%s) - start ))
{
  echo "# Tables I and II, every task"
  echo
  echo "Made by \`scripts/paper.sh $*\` (\`-j $jobs\`) with \`$(build/kpam2 --version | head -n 1)\` in ${wall} s on $(nproc) cores."
  echo "The combined tables are [table.md](table.md) (also .csv, .tex), the report [report.html](report.html);"
  echo "each scenario's run is in its directory (logs and generated objects are not committed)."
} > "$out/RUN.md"
cat "$out/table.md"
echo "paper: ${wall} s; tables in $out/"
