#!/usr/bin/env bash
# Faults during a run, through the CLI, with the test-only fault injection KPAM2_INJECT_FAULT
# (lib/run/runner.h): with --isolate a trial whose process dies (SIGSEGV, SIGABRT, SIGKILL)
# becomes a `crash` record and every other record equals a clean run's; an exception in an agent is
# an `error` record with or without --isolate; a crash without --isolate kills the run, and --resume
# finishes it identical to a clean run; --isolate alone changes no result; Ctrl-C with --isolate
# resumes as without; a diverging simulation becomes `sim_diverged` records.
# Usage: isolate_test.sh KPAM2 DATA_DIR
set -u
kpam2="$1"
data="$2"
scenario="$data/scenarios/faults.json"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }
check() {  # expected_code description command...
  local want="$1" what="$2"
  shift 2
  out=$("$@" 2>&1)
  code=$?
  if [ "$code" -ne "$want" ]; then bad "$what: exit $code, want $want; output: $(echo "$out" | tail -n 5)"; else ok "$what"; fi
}
same() {  # dir_a dir_b description files...
  local a="$1" b="$2" what="$3" f
  shift 3
  for f in "$@"; do
    if cmp -s "$a/$f" "$b/$f"; then ok "$what: $f byte-identical"; else bad "$what: $f differs"; fi
  done
}
line_of() { grep -F "{\"id\":\"$2\"," "$1/trials.jsonl"; }  # dir trial_id
# others_same DIR_A DIR_B ID WHAT: every trials.jsonl line but ID's is the same in both.
others_same() {
  if cmp -s <(grep -vF "{\"id\":\"$3\"," "$1/trials.jsonl") <(grep -vF "{\"id\":\"$3\"," "$2/trials.jsonl"); then
    ok "$4: the other trials are byte-identical to the clean run"
  else
    bad "$4: other trials differ from the clean run"
  fi
}
# expect_record DIR ID FAILURE DETAIL WHAT: ID's record has that failure and its detail contains DETAIL.
expect_record() {
  local l
  l=$(line_of "$1" "$2")
  case "$l" in
    *"\"success\":false,\"failure\":\"$3\",\"failure_detail\":\""*"$4"*) ok "$5: $2 recorded as $3 ($4)" ;;
    *) bad "$5: $2 is not a '$3' record with '$4': ${l:0:300}" ;;
  esac
}
total=$(grep -o '"trials": [0-9]*' "$scenario" | awk '{s += $2} END {print s}')
lines() { [ -f "$1" ] && wc -l < "$1" || echo 0; }
tables="trials.jsonl table.md table.csv table.tex table_instances.csv"

# The reference: a clean run, without isolation.
check 0 "clean run" "$kpam2" run "$scenario" --out "$tmp/ref" --quiet
[ "$(lines "$tmp/ref/trials.jsonl")" -eq "$total" ] && ok "the clean run has $total trials" || bad "clean run trial count"

# --isolate changes no result, on one or two processes.
check 0 "--isolate -j 2" "$kpam2" run "$scenario" --out "$tmp/iso" --isolate -j 2 --quiet
same "$tmp/ref" "$tmp/iso" "--isolate vs threads" $tables
check 0 "--isolate -j 1" "$kpam2" run "$scenario" --out "$tmp/iso1" --isolate
case "$out" in *"on 1 process (isolated)"*) ok "progress says the trials run isolated" ;; *) bad "progress: $out" ;; esac
same "$tmp/ref" "$tmp/iso1" "--isolate -j 1 vs threads" trials.jsonl

# A segmentation fault in one trial, with --isolate: a crash record, the sweep goes on.
check 0 "--isolate with a SIGSEGV in closed_loop/1" env KPAM2_INJECT_FAULT=closed_loop/1:segv \
  "$kpam2" run "$scenario" --out "$tmp/segv" --isolate -j 2 --quiet
[ "$(lines "$tmp/segv/trials.jsonl")" -eq "$total" ] && ok "all $total trials recorded" || bad "segv run trial count"
expect_record "$tmp/segv" closed_loop/1 crash "killed by SIGSEGV (signal 11)" "SIGSEGV"
others_same "$tmp/ref" "$tmp/segv" closed_loop/1 "SIGSEGV"
grep -q "1 crash |" "$tmp/segv/table.md" && ok "table.md lists the crash" || bad "table.md lacks '1 crash'"
head -n 1 "$tmp/segv/table.csv" | grep -q ",error,crash," && ok "table.csv has a crash column" || bad "table.csv header"
grep -q '"id": "closed_loop/1"' "$tmp/segv/timing.jsonl" && ok "timing.jsonl has the crashed trial" || bad "timing.jsonl lacks closed_loop/1"
check 0 "kpam2 table reads the crash record" "$kpam2" table "$tmp/segv"

# SIGABRT and SIGKILL (as from the OOM killer) in two trials at once.
check 0 "--isolate with SIGABRT in open_loop/0 and SIGKILL in closed_loop/3" \
  env KPAM2_INJECT_FAULT=open_loop/0:abort,closed_loop/3:kill "$kpam2" run "$scenario" --out "$tmp/abort" --isolate -j 2 --quiet
expect_record "$tmp/abort" open_loop/0 crash "killed by SIGABRT (signal 6)" "SIGABRT"
expect_record "$tmp/abort" closed_loop/3 crash "killed by SIGKILL (signal 9)" "SIGKILL"
if cmp -s <(grep -vF -e '{"id":"open_loop/0",' -e '{"id":"closed_loop/3",' "$tmp/ref/trials.jsonl") \
          <(grep -vF -e '{"id":"open_loop/0",' -e '{"id":"closed_loop/3",' "$tmp/abort/trials.jsonl"); then
  ok "SIGABRT + SIGKILL: the other trials are byte-identical to the clean run"
else
  bad "SIGABRT + SIGKILL: other trials differ"
fi

# An exception in an agent: an error record, without and with --isolate, the same bytes.
check 0 "an exception in closed_loop/1's agent" env KPAM2_INJECT_FAULT=closed_loop/1:throw \
  "$kpam2" run "$scenario" --out "$tmp/throw" -j 2 --quiet
expect_record "$tmp/throw" closed_loop/1 error "fault injected by KPAM2_INJECT_FAULT" "exception"
others_same "$tmp/ref" "$tmp/throw" closed_loop/1 "exception"
check 0 "an exception in closed_loop/1's agent, --isolate" env KPAM2_INJECT_FAULT=closed_loop/1:throw \
  "$kpam2" run "$scenario" --out "$tmp/throw_iso" --isolate --quiet
same "$tmp/throw" "$tmp/throw_iso" "exception, --isolate vs threads" $tables

# A segmentation fault without --isolate takes the run down; --resume finishes it.
{ KPAM2_INJECT_FAULT=closed_loop/2:segv "$kpam2" run "$scenario" --out "$tmp/down" --quiet >/dev/null 2>&1; } 2>/dev/null
code=$?
[ "$code" -eq 139 ] && ok "SIGSEGV without --isolate kills the run (exit 139)" || bad "SIGSEGV without --isolate: exit $code, want 139"
n=$(lines "$tmp/down/trials.jsonl")
[ "$n" -eq 2 ] && ok "the two trials before it are on disk" || bad "after the crash trials.jsonl has $n lines, want 2"
[ -e "$tmp/down/table.md" ] && bad "a crashed run wrote tables" || ok "a crashed run writes no tables"
check 0 "--resume after the crash" "$kpam2" run "$scenario" --out "$tmp/down" --resume --quiet
same "$tmp/ref" "$tmp/down" "crashed + resumed vs clean" $tables

# Ctrl-C with --isolate: the whole process group gets SIGINT (as from a terminal); the trials in
# flight finish (none is recorded as a crash), exit 130, and --resume --isolate completes the run.
slow="$data/scenarios/sweep_small.json"  # renders every trial: a few tenths of a second each
check 0 "clean run of the slower scenario" "$kpam2" run "$slow" --out "$tmp/slow_ref" -j 2 --quiet
setsid "$kpam2" run "$slow" --out "$tmp/int" --isolate -j 2 --quiet >/dev/null 2>"$tmp/int.err" &
pid=$!
while [ "$(lines "$tmp/int/trials.jsonl")" -lt 2 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.02; done
kill -INT -- "-$pid" 2>/dev/null
wait "$pid"
code=$?
n=$(lines "$tmp/int/trials.jsonl")
if [ "$code" -eq 130 ]; then
  ok "Ctrl-C with --isolate exits 130 after $n trials"
else
  bad "Ctrl-C with --isolate: exit $code, want 130 ($n trials; stderr: $(tail -c 300 "$tmp/int.err"))"
fi
grep -q '"failure":"crash"' "$tmp/int/trials.jsonl" && bad "an interrupted trial was recorded as a crash" || ok "no crash records after Ctrl-C"
grep -q -- "--isolate --quiet --resume" "$tmp/int.err" && ok "the resume command keeps --isolate" || bad "resume command: $(grep -A1 'Resume with' "$tmp/int.err")"
check 0 "--resume --isolate after Ctrl-C" "$kpam2" run "$slow" --out "$tmp/int" --isolate -j 2 --resume --quiet
same "$tmp/slow_ref" "$tmp/int" "interrupted + resumed with --isolate vs clean" $tables

# A bad KPAM2_INJECT_FAULT is an input error, before anything is written.
check 2 "a malformed KPAM2_INJECT_FAULT" env KPAM2_INJECT_FAULT=closed_loop/1:melt "$kpam2" run "$scenario" --out "$tmp/melt"
case "$out" in *"KPAM2_INJECT_FAULT"*"unknown kind \"melt\""*) ok "… names the variable and the kind" ;; *) bad "message: $out" ;; esac
[ -e "$tmp/melt" ] && bad "a malformed KPAM2_INJECT_FAULT created --out" || ok "… and writes nothing"

# A diverging simulation: sim_diverged records, and the sweep completes.
check 0 "a scenario whose simulation diverges" "$kpam2" run "$data/scenarios/diverge.json" --out "$tmp/diverge" --quiet
expect_record "$tmp/diverge" closed_loop/0 sim_diverged "penetration: interpenetration" "divergence"
expect_record "$tmp/diverge" closed_loop/1 sim_diverged "penetration: interpenetration" "divergence"
grep -q "| 2 sim diverged |" "$tmp/diverge/table.md" && ok "table.md lists the divergences" || bad "table.md lacks '2 sim diverged'"

[ "$fail" -eq 0 ] && echo "isolate_test: all passed" || echo "isolate_test: FAILED"
exit "$fail"
