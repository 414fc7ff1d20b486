#!/usr/bin/env bash
# Process agents (the protocol of lib/agent/process_agent.h): the Python spiral-search example
# runs on the smoke peg-hole scenario beside the built-in closed loop with the same records for
# -j 1, -j 2, --isolate and either framing (JSON lines or binary frames); a command that cannot
# start, never says hello or speaks another protocol or framing is exit 2 naming the pointer, with
# nothing written; an agent that exits, hangs, answers garbage (a bad frame tag, a short frame, an
# unknown command type), reports an error or returns NaN makes an agent_error record and the run
# goes on (the next trial gets a new process).
# Usage: process_agent_test.sh KPAM2 DATA_DIR
set -u
kpam2="$1"
data="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
source "$(dirname "$0")/test_lib.sh"
py=/usr/bin/python3
[ -x "$py" ] || py=python3

scenario() { smoke_with_methods "$@"; }  # OUT METHODS_JSON (test_lib.sh)

spiral="$root/examples/agents/spiral_search/spiral_agent.py"
scenario "$tmp/spiral.json" '[{"name": "closed_loop", "trials": 4},
  {"name": "spiral", "trials": 4, "agent": {"command": ["'"$py"'", "'"$spiral"'"], "params": {"depth_m": 0.018}}}]'
check 0 "the Python spiral search beside the closed loop" "$kpam2" run "$tmp/spiral.json" --out "$tmp/a" --quiet --render none
n=$(grep -c '"method":"spiral"' "$tmp/a/trials.jsonl")
[ "$n" -eq 4 ] && ok "4 spiral records" || bad "spiral records: $n"
grep '"method":"spiral"' "$tmp/a/trials.jsonl" | grep -q agent_error && bad "the example had an agent_error" || ok "no agent_error"
check 0 "again with -j 2" "$kpam2" run "$tmp/spiral.json" --out "$tmp/b" --quiet --render none -j 2
cmp -s "$tmp/a/trials.jsonl" "$tmp/b/trials.jsonl" && ok "-j 2: byte-identical records" || bad "-j 2 differs"
check 0 "again with --isolate" "$kpam2" run "$tmp/spiral.json" --out "$tmp/c" --quiet --render none --isolate -j 2
cmp -s "$tmp/a/trials.jsonl" "$tmp/c/trials.jsonl" && ok "--isolate: byte-identical records" || bad "--isolate differs"
scenario "$tmp/spiral_json.json" '[{"name": "closed_loop", "trials": 4},
  {"name": "spiral", "trials": 4, "agent": {"command": ["'"$py"'", "'"$spiral"'", "--json"], "params": {"depth_m": 0.018}}}]'
check 0 "the spiral search over the JSON framing" "$kpam2" run "$tmp/spiral_json.json" --out "$tmp/d" --quiet --render none
cmp -s "$tmp/a/trials.jsonl" "$tmp/d/trials.jsonl" && ok "JSON and binary framings: byte-identical records" || bad "the framings differ"
grep -q '"working_dir"' "$tmp/a/scenario.resolved.json" && ok "the resolved scenario records the command's directory" ||
  bad "no working_dir in the resolved scenario"

misbehave="$data/agents/misbehave.py"
for spec in 'missing|["'"$tmp"'/no_such_agent"]|cannot start' 'silent|["'"$py"'", "'"$misbehave"'", "no-hello"]|did not answer within' \
            'old|["'"$py"'", "'"$misbehave"'", "old"]|protocol 0' 'exits|["true"]|exited' \
            'framing|["'"$py"'", "'"$misbehave"'", "framing-x"]|framing "x"'; do
  IFS='|' read -r name cmd why <<<"$spec"
  scenario "$tmp/$name.json" '[{"name": "closed_loop", "trials": 1}, {"name": "mine", "trials": 1, "agent": {"command": '"$cmd"', "timeout_ms": 500}}]'
  check 2 "a process agent that is $name" "$kpam2" run "$tmp/$name.json" --out "$tmp/out_$name" --quiet
  expect_in "/methods/1/agent/command" "$name names the pointer"
  expect_in "$why" "$name says why"
  [ -e "$tmp/out_$name" ] && bad "$name wrote $tmp/out_$name" || ok "$name wrote nothing"
done
scenario "$tmp/both.json" '[{"name": "mine", "trials": 1, "agent": {"command": ["true"], "plugin": "x.so"}}]'
check 2 "plugin and command at once" "$kpam2" validate "$tmp/both.json"
expect_in "exactly one of" "the rule"

methods='[{"name": "closed_loop", "trials": 1}'
for f in exit slow garbage error nan none; do
  methods="$methods"', {"name": "m_'"$f"'", "trials": 2, "agent": {"command": ["'"$py"'", "'"$misbehave"'"], "timeout_ms": 1000, "params": {"fail": "'"$f"'"}}}'
done
for f in exit garbage error nan short badtype none; do
  methods="$methods"', {"name": "b_'"$f"'", "trials": 2, "agent": {"command": ["'"$py"'", "'"$misbehave"'", "binary"], "timeout_ms": 1000, "params": {"fail": "'"$f"'"}}}'
done
scenario "$tmp/bad.json" "$methods]"
check 0 "a run with misbehaving process agents finishes" "$kpam2" run "$tmp/bad.json" --out "$tmp/bad" --quiet --render none
for f in m_exit m_slow m_garbage m_error m_nan b_exit b_garbage b_error b_nan b_short b_badtype; do
  c=$(grep "\"method\":\"$f\"" "$tmp/bad/trials.jsonl" | grep -c '"failure":"agent_error"')
  [ "$c" -eq 2 ] && ok "$f: both trials agent_error (a new process for the second)" ||
    bad "$f: $(grep "\"method\":\"$f\"" "$tmp/bad/trials.jsonl" | cut -c1-250)"
done
grep '"method":"b_garbage"' "$tmp/bad/trials.jsonl" | grep -q 'tagged \\"XYZ\\\\xff\\"' && ok "an unknown frame tag is named, its bytes escaped" ||
  bad "b_garbage: $(grep '"method":"b_garbage"' "$tmp/bad/trials.jsonl" | head -1 | cut -c1-300)"
grep '"method":"b_error"' "$tmp/bad/trials.jsonl" | grep -q "asked to fail at a step" && ok "binary framing: the agent's message is the detail" ||
  bad "b_error: no message"
grep '"method":"b_none"' "$tmp/bad/trials.jsonl" | grep -q agent_error && bad "a well-behaved binary agent got agent_error" ||
  ok "a well-behaved binary agent's trials are scored by the physics"
grep '"method":"m_error"' "$tmp/bad/trials.jsonl" | grep -q "asked to fail at a step" && ok "the agent's message is the detail" ||
  bad "no message"
grep '"method":"m_slow"' "$tmp/bad/trials.jsonl" | grep -q "did not answer within 1000 ms" && ok "a hung agent times out" || bad "no timeout"
grep '"method":"m_none"' "$tmp/bad/trials.jsonl" | grep -q agent_error && bad "a well-behaved agent got agent_error" ||
  ok "a well-behaved agent's trials are scored by the physics"
exit $fail
