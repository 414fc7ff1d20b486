#!/usr/bin/env bash
# The Slurm scripts for real: installs Debian's slurm-wlm and munge (once), starts a private
# single-node cluster on localhost by hand (munged, slurmctld, slurmd as root, no systemd, no
# cgroups, its own ports, sockets and state in a temporary directory), submits a 3-shard sweep of
# a small scenario with scripts/slurm/submit.sh, waits for the merge job (bounded), and checks that
# the merged trials.jsonl and table.md equal a single-process run. Stops the daemons it started.
# Prints "slurm_test: SKIP: <reason>" (exit 0) only when this machine cannot run Slurm.
# Usage: .ci/slurm_test.sh [KPAM2]   (default build/kpam2)
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
repo=$(pwd)
kpam2=$(realpath -m "${1:-build/kpam2}")
scenario="$repo/tests/data/scenarios/sweep_small.json"
shards=3
timeout_s=300

skip() { echo "slurm_test: SKIP: $*"; exit 0; }
[ -x "$kpam2" ] || { echo "slurm_test: FAIL: no kpam2 binary at $kpam2"; exit 1; }
[ "$(id -u)" -eq 0 ] || skip "needs root to install Slurm and start its daemons"

# Install (idempotent: only what is missing).
if ! dpkg -s slurm-wlm munge >/dev/null 2>&1; then
  echo "slurm_test: installing slurm-wlm and munge"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge; } \
    >/tmp/slurm_test_apt.log 2>&1 || skip "cannot install slurm-wlm and munge (see /tmp/slurm_test_apt.log)"
fi
for tool in munged munge slurmctld slurmd sbatch scontrol sinfo; do
  command -v "$tool" >/dev/null || skip "$tool is missing after installing slurm-wlm and munge"
done

work=$(mktemp -d /tmp/kpam2-slurm-test.XXXXXX)
chmod 711 "$work"  # munged wants its socket directory traversable
mkdir -p "$work/state" "$work/spool"
pids=()
cleanup() {
  if [ -n "${SLURM_CONF:-}" ]; then
    for j in ${array_job:-} ${merge_job:-}; do scancel "$j" >/dev/null 2>&1; done
  fi
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
  if [ "${keep_work:-0}" -eq 0 ]; then rm -rf "$work"; else echo "slurm_test: kept $work"; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() {
  echo "slurm_test: FAIL: $*"
  for f in "$work"/*.log "$work"/out/logs/*.out; do
    [ -f "$f" ] && { echo "--- $f"; tail -n 25 "$f"; }
  done
  exit 1
}
daemons_down() {
  echo "--- daemon logs"; tail -n 15 "$work"/*.log 2>/dev/null
  skip "$*"
}

# munged with a private key and socket (leaves any system munged alone).
dd if=/dev/urandom of="$work/munge.key" bs=1024 count=1 status=none && chmod 400 "$work/munge.key"
munged -F --force --socket="$work/munge.sock" --key-file="$work/munge.key" --pid-file="$work/munged.pid" \
  --log-file="$work/munged.log" --seed-file="$work/munged.seed" >/dev/null 2>&1 &
pids+=($!)
for _ in $(seq 50); do [ -S "$work/munge.sock" ] && break; sleep 0.1; done
munge -S "$work/munge.sock" -n | unmunge -S "$work/munge.sock" >/dev/null 2>&1 || daemons_down "munged does not work here"

node=$(hostname -s)
port=$((20000 + RANDOM % 20000))
cat >"$work/slurm.conf" <<EOF
ClusterName=kpam2ci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge.sock
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
MinJobAge=3600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >"$work/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$node" >"$work/slurmd.out.log" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 60); do
  state=$(sinfo -h -n "$node" -o %T 2>/dev/null)
  [ "$state" = "idle" ] && break
  sleep 0.5
done
[ "$state" = "idle" ] || daemons_down "the node did not come up (state '${state:-none}')"
echo "slurm_test: cluster up: $(sinfo -h -o '%P %a %D %T %N') (slurm $(sinfo -V | awk '{print $2}'))"

# The reference: a single-process run of the same scenario.
"$kpam2" run "$scenario" --out "$work/single" --quiet >/dev/null 2>"$work/single.log" ||
  fail "the single-process run failed: $(tail -n 5 "$work/single.log")"

out_dir="$work/out"
submitted=$(KPAM2_BIN="$kpam2" scripts/slurm/submit.sh "$scenario" "$out_dir" "$shards" --time=10) ||
  fail "submit.sh failed: $submitted"
echo "$submitted" | sed 's/^/slurm_test: /'
array_job=$(echo "$submitted" | awk '/^array job:/ {print $3}')
merge_job=$(echo "$submitted" | awk '/^merge job:/ {print $3}')
[ -n "$array_job" ] && [ -n "$merge_job" ] || fail "could not read the job ids from submit.sh"
dependency=$(scontrol show job "$merge_job" | grep -o 'JobState=[A-Z]* \|Dependency=[^ ]*' | tr '\n' ' ')
echo "slurm_test: merge job: $dependency"
case "$dependency" in
  *"Dependency=afterok:$array_job"* | *JobState=RUNNING* | *JobState=COMPLETED*) ;;
  *) fail "the merge job does not wait for the array: $dependency" ;;
esac

start=$(date +%s)
merge_state=""
while :; do
  merge_state=$(scontrol show job "$merge_job" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1)
  case "$merge_state" in
    COMPLETED) break ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE) fail "merge job $merge_state" ;;
  esac
  [ $(($(date +%s) - start)) -lt "$timeout_s" ] || { squeue; fail "timed out after $timeout_s s (merge job ${merge_state:-gone})"; }
  sleep 1
done
echo "slurm_test: array and merge done in $(($(date +%s) - start)) s"
for i in $(seq 0 $((shards - 1))); do
  tasks=$(scontrol show job "${array_job}_$i" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1)
  [ "$tasks" = "COMPLETED" ] || fail "array task $i is ${tasks:-unknown}"
  grep -q "\"shard\": \"$i/$shards\"" "$out_dir/shard_$i/scenario.resolved.json" || fail "shard_$i does not record shard $i/$shards"
done
for f in trials.jsonl table.md table.csv; do
  cmp -s "$work/single/$f" "$out_dir/$f" || fail "merged $f differs from the single-process run"
  echo "slurm_test: merged $f == single-process $f"
done
echo "slurm_test: PASS: $shards-shard Slurm array + afterok merge equals a single-process run ($(wc -l <"$out_dir/trials.jsonl") trials)"
