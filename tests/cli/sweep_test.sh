#!/usr/bin/env bash
# Sweeps at scale through the CLI: -j 2 equals -j 1; a run killed with kill -9 (plus a torn last
# line) and resumed equals an uninterrupted one; SIGINT prints the resume command and exits 130;
# shards 0/3, 1/3, 2/3 merged equal the single run; merge and run refuse what they must (exit 2).
# Usage: sweep_test.sh KPAM2 DATA_DIR
set -u
kpam2="$1"
data="$2"
scenario="$data/scenarios/sweep_small.json"
other="$data/scenarios/tiny.json"
. "$(dirname "$0")/test_lib.sh"
same() {  # dir_a dir_b description files...
  local a="$1" b="$2" what="$3" f
  shift 3
  for f in "$@"; do
    if cmp -s "$a/$f" "$b/$f"; then ok "$what: $f byte-identical"; else bad "$what: $f differs"; fi
  done
}
lines() { [ -f "$1" ] && wc -l < "$1" || echo 0; }
wait_lines() {  # file n pid: until file has n lines (or the process ended)
  while [ "$(lines "$1")" -lt "$2" ] && kill -0 "$3" 2>/dev/null; do sleep 0.02; done
}
total=$(grep -o '"trials": [0-9]*' "$scenario" | awk '{s += $2} END {print s}')
tables="trials.jsonl table.md table.csv table.tex table_instances.csv"

# The reference: an uninterrupted run on one thread.
"$kpam2" run "$scenario" --out "$tmp/ref" --quiet >/dev/null 2>"$tmp/ref.err"
code=$?
[ "$code" -eq 0 ] && ok "reference run" || bad "reference run: exit $code: $(cat "$tmp/ref.err")"
[ "$(lines "$tmp/ref/trials.jsonl")" -eq "$total" ] && ok "reference has $total trials" || bad "reference trial count"
[ -s "$tmp/ref.err" ] && bad "--quiet printed: $(cat "$tmp/ref.err")" || ok "--quiet prints nothing on stderr"

check 0 "-j 2" "$kpam2" run "$scenario" --out "$tmp/j2" -j 2 --quiet
same "$tmp/ref" "$tmp/j2" "-j 2 vs -j 1" $tables

# kill -9 in the middle, a torn last line on top, then --resume.
"$kpam2" run "$scenario" --out "$tmp/killed" -j 2 --quiet >/dev/null 2>&1 &
pid=$!
wait_lines "$tmp/killed/trials.jsonl" 3 "$pid"
if kill -9 "$pid" 2>/dev/null; then
  wait "$pid" 2>/dev/null
  n=$(lines "$tmp/killed/trials.jsonl")
  [ "$n" -lt "$total" ] && ok "killed with kill -9 after $n of $total trials" || bad "kill -9 came too late ($n lines)"
  printf '{"id":"open_loop/3","trial":3,"task":"peg_h' >>"$tmp/killed/trials.jsonl"
  check 0 "--resume after kill -9" "$kpam2" run "$scenario" --out "$tmp/killed" -j 2 --resume
  expect_in "torn last line" "resume warns about the torn line"
  expect_in "already done" "resume reports the trials it keeps"
  same "$tmp/ref" "$tmp/killed" "killed + resumed vs uninterrupted" $tables
else
  bad "the run finished before it could be killed (trials too fast for this test?)"
fi

# SIGINT: stop taking trials, finish those in flight, print the resume command, exit 130.
"$kpam2" run "$scenario" --out "$tmp/int" >/dev/null 2>"$tmp/int.err" &
pid=$!
wait_lines "$tmp/int/trials.jsonl" 2 "$pid"
check 2 "a second run on a directory being written" "$kpam2" run "$scenario" --out "$tmp/int" --resume --quiet
expect_in "another kpam2 process" "the result directory is locked"
kill -INT "$pid" 2>/dev/null
wait "$pid"
code=$?
out=$(cat "$tmp/int.err")
[ "$code" -eq 130 ] && ok "SIGINT exits 130" || bad "SIGINT: exit $code, want 130; stderr: $out"
expect_in "Resume with:" "SIGINT prints how to resume"
resume_cmd=$(grep -A1 "Resume with:" "$tmp/int.err" | tail -n 1)
case "$resume_cmd" in
  *" run "*"--out $tmp/int"*"--resume"*) ok "the resume command: $resume_cmd" ;;
  *) bad "resume command looks wrong: '$resume_cmd'" ;;
esac
[ -e "$tmp/int/table.md" ] && bad "an interrupted run wrote tables" || ok "an interrupted run writes no tables"
check 0 "the printed resume command" eval "$resume_cmd"
same "$tmp/ref" "$tmp/int" "interrupted + resumed vs uninterrupted" $tables

# Shards 0/3, 1/3, 2/3 (two at a time), merged.
pids=""
for i in 0 1 2; do
  "$kpam2" run "$scenario" --out "$tmp/shard_$i" --shard "$i/3" --quiet >/dev/null 2>&1 &
  pids="$pids $!"
  [ "$i" -eq 0 ] && { wait "$!" || bad "shard 0/3 failed"; pids=""; }
done
for p in $pids; do wait "$p" || bad "a shard failed"; done
grep -q '"shard": "1/3"' "$tmp/shard_1/scenario.resolved.json" && ok "shard 1/3 recorded in scenario.resolved.json" \
  || bad "scenario.resolved.json of shard 1/3 does not record the shard"
n=$(cat "$tmp"/shard_*/trials.jsonl | wc -l)
[ "$n" -eq "$total" ] && ok "the three shards hold $total trials" || bad "shards hold $n trials, want $total"
check 0 "merge the shards (any order)" "$kpam2" merge "$tmp/shard_2" "$tmp/shard_0" "$tmp/shard_1" --out "$tmp/merged"
same "$tmp/ref" "$tmp/merged" "merged shards vs single run" $tables scenario.resolved.json
check 0 "table of the merged directory" "$kpam2" table "$tmp/merged"
[ "$out" = "$(cat "$tmp/ref/table.md")" ] && ok "kpam2 table on the merge prints table.md" || bad "kpam2 table differs"

# Refusals.
check 0 "a run of another scenario" "$kpam2" run "$other" --out "$tmp/other" --quiet
check 2 "merge shards of different scenarios" "$kpam2" merge "$tmp/shard_0" "$tmp/other" --out "$tmp/m_bad"
expect_in "different scenarios" "mismatched scenarios"
check 2 "merge a shard twice" "$kpam2" merge "$tmp/shard_0" "$tmp/shard_1" "$tmp/shard_1" "$tmp/shard_2" --out "$tmp/m_dup"
expect_in "duplicated" "duplicated trials"
check 2 "merge with a shard missing" "$kpam2" merge "$tmp/shard_0" "$tmp/shard_1" --out "$tmp/m_part"
expect_in "--allow-partial" "missing trials"
[ -e "$tmp/m_bad/trials.jsonl" ] || [ -e "$tmp/m_dup/trials.jsonl" ] || [ -e "$tmp/m_part/trials.jsonl" ] \
  && bad "a refused merge wrote trials.jsonl" || ok "refused merges write nothing"
check 0 "merge with a shard missing, --allow-partial" "$kpam2" merge "$tmp/shard_0" "$tmp/shard_1" --out "$tmp/m_part" --allow-partial
check 2 "merge into a directory with results" "$kpam2" merge "$tmp/shard_0" "$tmp/shard_1" "$tmp/shard_2" --out "$tmp/other"
check 2 "merge into one of its inputs" "$kpam2" merge "$tmp/shard_0" "$tmp/shard_1" "$tmp/shard_2" --out "$tmp/shard_0"
cp "$tmp/other/trials.jsonl" "$tmp/other.trials"
check 2 "--out holding another scenario's results" "$kpam2" run "$scenario" --out "$tmp/other" --quiet
expect_in "--overwrite" "suggests --overwrite"
cmp -s "$tmp/other/trials.jsonl" "$tmp/other.trials" && ok "… and leaves them alone" || bad "refused run changed trials.jsonl"
check 2 "--resume on another scenario's results" "$kpam2" run "$scenario" --out "$tmp/other" --resume --quiet
expect_in "cannot resume" "resume of another scenario"
check 2 "--out holding this scenario's results, without --resume" "$kpam2" run "$scenario" --out "$tmp/ref" --quiet
expect_in "--resume" "suggests --resume"
check 2 "--resume of a shard with another --shard" "$kpam2" run "$scenario" --out "$tmp/shard_0" --shard 1/3 --resume
check 0 "--overwrite replaces another scenario's results" "$kpam2" run "$other" --out "$tmp/shard_0" --overwrite --quiet
check 0 "--resume of a finished run runs nothing" "$kpam2" run "$scenario" --out "$tmp/ref" --resume
expect_in "$total of $total trials already done" "nothing left to run"
same "$tmp/j2" "$tmp/ref" "finished run resumed" $tables
for s in 3/3 1/0 a/b; do check 2 "--shard $s is a usage error" "$kpam2" run "$other" --out "$tmp/never" --shard "$s"; done
check 2 "--resume with --overwrite" "$kpam2" run "$other" --out "$tmp/never" --resume --overwrite
[ -e "$tmp/never" ] && bad "a usage error wrote $tmp/never" || ok "usage errors write nothing"

# Progress: plain lines when stderr is not a terminal, the self-updating bar on a terminal.
check 0 "progress on a pipe" "$kpam2" run "$other" --out "$tmp/progress"
expect_in "kpam2: finished: 2/2 trials" "plain-line summary"
if command -v script >/dev/null; then
  out=$(script -qec "$kpam2 run $other --out $tmp/progress_tty >/dev/null" /dev/null 2>&1)
  expect_in "[########################] 2/2 trials" "terminal progress bar"
  expect_in "ETA" "terminal progress ETA"
fi
exit $fail
