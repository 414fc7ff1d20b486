#!/usr/bin/env bash
# Merges the shards of a sweep (scripts/slurm/sweep.sbatch) into OUT itself:
#   kpam2 merge OUT/shard_0 … OUT/shard_(N-1) --out OUT --overwrite
# → OUT/trials.jsonl in trial order, OUT/table.md/.csv/.tex, OUT/scenario.resolved.json, equal to a
# single-process run. submit.sh runs it after the array with --dependency=afterok:<array id>.
# Arguments or environment: OUT (KPAM2_OUT), N (KPAM2_SHARDS); KPAM2_BIN as in sweep.sbatch.
#SBATCH --job-name=kpam2-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
out="${1:-${KPAM2_OUT:-}}"
shards="${2:-${KPAM2_SHARDS:-}}"
die() { echo "merge.sbatch: $*" >&2; exit 2; }
[ -n "$out" ] && [ -n "$shards" ] || die "usage: sbatch merge.sbatch OUT NSHARDS (or KPAM2_OUT, KPAM2_SHARDS)"
kpam2="${KPAM2_BIN:-}"
if [ -z "$kpam2" ]; then
  kpam2="${SLURM_SUBMIT_DIR:-.}/build/kpam2"
  [ -x "$kpam2" ] || kpam2=kpam2
fi
dirs=()
for ((i = 0; i < shards; ++i)); do dirs+=("$out/shard_$i"); done
exec "$kpam2" merge "${dirs[@]}" --out "$out" --overwrite
