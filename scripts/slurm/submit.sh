#!/usr/bin/env bash
# Submits a kpam2 sweep to Slurm: an array of NSHARDS tasks (scripts/slurm/sweep.sbatch, shard I
# into OUT/shard_I) and a merge job (scripts/slurm/merge.sbatch, into OUT) that starts when every
# task has succeeded (--dependency=afterok) and is cancelled if one fails. Logs go to OUT/logs/.
# Usage: scripts/slurm/submit.sh SCENARIO OUT NSHARDS [sbatch options for both jobs…]
#   e.g. scripts/slurm/submit.sh scenarios/paper/peg_hole.json results/peg_hole 8 --partition=cpu --time=2:00:00
# KPAM2_BIN: the binary (default: build/kpam2 of this checkout). Prints the two job ids.
# KPAM2_SWEEP: a parameter sweep's options instead of a run (e.g. KPAM2_SWEEP="--vary
# /hole/clearance_mm=0.1,0.2,0.4"): every shard runs kpam2 sweep, the merge joins them point by point.
# Resubmitting the same command after a failure resumes the unfinished shards.
set -euo pipefail
die() { echo "submit.sh: $*" >&2; exit 2; }
[ $# -ge 3 ] || die "usage: submit.sh SCENARIO OUT NSHARDS [sbatch options…]"
here=$(cd "$(dirname "$0")" && pwd)
scenario=$(realpath "$1") || die "no scenario $1"
out=$(realpath -m "$2")
shards="$3"
shift 3
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "NSHARDS must be a positive integer, got '$shards'"
export KPAM2_BIN="${KPAM2_BIN:-$(realpath -m "$here/../../build/kpam2")}"
[ -x "$KPAM2_BIN" ] || die "no kpam2 binary at $KPAM2_BIN (build it, or set KPAM2_BIN)"
command -v sbatch >/dev/null || die "sbatch not found (is this a Slurm login node?)"
"$KPAM2_BIN" validate "$scenario" >/dev/null  # a bad scenario fails here, not in every task
if [ -n "${KPAM2_SWEEP:-}" ]; then  # every point of the sweep checked here too
  read -r -a sweep_args <<<"$KPAM2_SWEEP"
  "$KPAM2_BIN" sweep "$scenario" "${sweep_args[@]}" --out "$out" --dry-run >/dev/null
  export KPAM2_SWEEP
fi
mkdir -p "$out/logs"
array=$(sbatch --parsable --array="0-$((shards - 1))" --output="$out/logs/shard_%a.out" --export=ALL "$@" \
  "$here/sweep.sbatch" "$scenario" "$out")
array="${array%%;*}"
merge=$(sbatch --parsable --dependency="afterok:$array" --kill-on-invalid-dep=yes --output="$out/logs/merge.out" \
  --export=ALL "$@" "$here/merge.sbatch" "$out" "$shards")
merge="${merge%%;*}"
echo "array job: $array ($shards shards of $scenario into $out/shard_*)"
echo "merge job: $merge (after the array succeeds; $([ -n "${KPAM2_SWEEP:-}" ] && echo "the sweep in $out/sweep.csv" || echo "tables in $out/table.md"))"
