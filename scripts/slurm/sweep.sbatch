#!/usr/bin/env bash
# One shard of a kpam2 sweep per array task: task I of an array of N runs
#   kpam2 run SCENARIO --out OUT/shard_I --shard I/N --resume
# so a requeued or resubmitted task continues where it stopped (a shard already complete runs
# nothing). Submit with scripts/slurm/submit.sh, or by hand:
#   sbatch --array=0-3 scripts/slurm/sweep.sbatch SCENARIO OUT
# A parameter sweep instead of a run: KPAM2_SWEEP holds the sweep's options (split at spaces, e.g.
# "--vary /hole/clearance_mm=0.1,0.2 --zip"); the task then runs
#   kpam2 sweep SCENARIO $KPAM2_SWEEP --out OUT/shard_I --shard I/N --resume
# and merge.sbatch's kpam2 merge joins the sweep shards point by point.
# Arguments or environment: SCENARIO (KPAM2_SCENARIO), OUT (KPAM2_OUT); KPAM2_BIN is the binary
# (default: build/kpam2 under the submit directory, else kpam2 on PATH). Trials run on the task's
# CPUs (-j $SLURM_CPUS_PER_TASK; ask for more with --cpus-per-task). Array ids must be 0..N-1.
#SBATCH --job-name=kpam2-sweep
#SBATCH --cpus-per-task=1
#SBATCH --requeue
set -euo pipefail
scenario="${1:-${KPAM2_SCENARIO:-}}"
out="${2:-${KPAM2_OUT:-}}"
die() { echo "sweep.sbatch: $*" >&2; exit 2; }
[ -n "$scenario" ] && [ -n "$out" ] || die "usage: sbatch --array=0-(N-1) sweep.sbatch SCENARIO OUT (or KPAM2_SCENARIO, KPAM2_OUT)"
[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || die "not an array task: submit with sbatch --array=0-(N-1)"
index="$SLURM_ARRAY_TASK_ID"
count="${SLURM_ARRAY_TASK_COUNT:?}"
[ "${SLURM_ARRAY_TASK_MIN:-0}" -eq 0 ] && [ "${SLURM_ARRAY_TASK_MAX:-$((count - 1))}" -eq $((count - 1)) ] ||
  die "array ids must be 0..N-1 (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} for $count tasks)"
kpam2="${KPAM2_BIN:-}"
if [ -z "$kpam2" ]; then
  kpam2="${SLURM_SUBMIT_DIR:-.}/build/kpam2"
  [ -x "$kpam2" ] || kpam2=kpam2
fi
echo "sweep.sbatch: shard $index/$count of $scenario on $(hostname) (job ${SLURM_ARRAY_JOB_ID:-?}_$index)"
if [ -n "${KPAM2_SWEEP:-}" ]; then
  read -r -a sweep_args <<<"$KPAM2_SWEEP"
  exec "$kpam2" sweep "$scenario" "${sweep_args[@]}" --out "$out/shard_$index" --shard "$index/$count" \
    -j "${SLURM_CPUS_PER_TASK:-1}" --resume
fi
exec "$kpam2" run "$scenario" --out "$out/shard_$index" --shard "$index/$count" -j "${SLURM_CPUS_PER_TASK:-1}" --resume
