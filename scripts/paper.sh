#!/usr/bin/env bash
# The paper's Tables I and II for every task that exists: runs each scenarios/paper/*.json into
# results/paper/<scenario>/ (trials.jsonl, its own tables, scenario.resolved.json) and builds the
# combined tables in results/paper/ (table.md, table.csv, table.tex), a gallery per scenario, the
# plots and report.html, with the command, the revision and the wall time in results/paper/RUN.md.
# Usage: scripts/paper.sh [OUT_DIR]          the grasped-start scenarios (Tables I and II) → results/paper
#        scripts/paper.sh --pick [OUT_DIR]   the *_pick.json variants (start on the table) → results/paper_pick
set -euo pipefail
cd "$(dirname "$0")/.."
args="$*"
pick=0
if [ "${1:-}" = "--pick" ]; then pick=1; shift; fi
if [ $pick = 1 ]; then out="${1:-results/paper_pick}"; else out="${1:-results/paper}"; fi
jobs="${KPAM2_JOBS:-2}"
scripts/build.sh kpam2
start=$(date +%s)
dirs=()
for s in scenarios/paper/*.json; do
  case "$s" in *_pick.json) [ $pick = 1 ] || continue ;; *) [ $pick = 0 ] || continue ;; esac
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
  if [ $pick = 1 ]; then echo "# Tables I and II, every task, starting on the table (the pick)"; else echo "# Tables I and II, every task"; fi
  echo
  echo "Made by \`scripts/paper.sh${args:+ $args}\` (\`-j $jobs\`) with \`$(build/kpam2 --version | head -n 1)\` in ${wall} s on $(nproc) cores."
  echo "The combined tables are [table.md](table.md) (also .csv, .tex), the report [report.html](report.html);"
  echo "each scenario's run is in its directory (logs and generated objects are not committed)."
} > "$out/RUN.md"
cat "$out/table.md"
echo "paper: ${wall} s; tables in $out/"
