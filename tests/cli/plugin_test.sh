#!/usr/bin/env bash
# Plug-in agents (lib/agent/kpam2_agent_abi.h). The paper's closed-loop insertion agent behind the
# ABI (examples/agents/insertion_plugin) gives records byte-identical to the built-in closed_loop
# (but for the method's name and id), with -j 2 and --isolate too. A plug-in that is missing, not
# a library or of another ABI version is exit 2 naming the scenario pointer, with nothing written;
# one that fails at create or at a step, or returns a non-finite command, makes agent_error
# records and the run goes on; one that segfaults under --isolate is a crash record.
# Usage: plugin_test.sh KPAM2 DATA_DIR INSERTION_PLUGIN FAULTY_PLUGIN WRONG_ABI_PLUGIN
set -u
kpam2="$1"
data="$2"
insertion="$3"
faulty="$4"
wrong_abi="$5"
root="$(cd "$(dirname "$0")/../.." && pwd)"
source "$(dirname "$0")/test_lib.sh"
py=/usr/bin/python3
[ -x "$py" ] || py=python3

scenario() { smoke_with_methods "$@"; }  # OUT METHODS_JSON (test_lib.sh)
# the records of METHOD in RUN_DIR, without id and method
records() {
  "$py" - "$1/trials.jsonl" "$2" <<'PY'
import json, sys
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r["method"] == sys.argv[2]:
        r.pop("id"); r.pop("method")
        print(json.dumps(r, sort_keys=True))
PY
}

scenario "$tmp/same.json" '[{"name": "closed_loop", "trials": 4},
  {"name": "insertion_plugin", "trials": 4, "agent": {"plugin": "'"$insertion"'", "params": {"note": "the built-in agent"}}}]'
check 0 "run the built-in and the plug-in closed loop" "$kpam2" run "$tmp/same.json" --out "$tmp/same" --quiet --render none
[ "$(grep -c . "$tmp/same/trials.jsonl")" -eq 8 ] && ok "8 records" || bad "records: $(grep -c . "$tmp/same/trials.jsonl")"
a=$(records "$tmp/same" closed_loop)
b=$(records "$tmp/same" insertion_plugin)
[ -n "$a" ] && [ "$a" = "$b" ] && ok "the plug-in's records are the built-in's (but for method and id)" ||
  bad "plug-in records differ: $(diff <(echo "$a") <(echo "$b") | head -5)"
named=$("$py" -c 'import json, sys; print(json.load(open(sys.argv[1]))["methods"][1]["agent"]["plugin"])' "$tmp/same/scenario.resolved.json")
grep -q '"params": {' "$tmp/same/scenario.resolved.json" && [ "${named:0:1}" != / ] &&
  [ "$(cd "$tmp/same" && realpath "$named")" = "$(realpath "$insertion")" ] &&
  ok "the resolved scenario names the plug-in relative to the run directory ($named), and its params" ||
  bad "resolved scenario's agent block: plugin '$named'"
# Shards written at other depths and merged: the merged resolved scenario still finds the plug-in,
# and a trial replays from it byte for byte.
check 0 "shard 0/2" "$kpam2" run "$tmp/same.json" --out "$tmp/sh/one" --quiet --render none --shard 0/2
check 0 "shard 1/2, deeper" "$kpam2" run "$tmp/same.json" --out "$tmp/sh/deeper/two" --quiet --render none --shard 1/2
check 0 "merge the shards" "$kpam2" merge "$tmp/sh/one" "$tmp/sh/deeper/two" --out "$tmp/merged"
cmp -s "$tmp/same/trials.jsonl" "$tmp/merged/trials.jsonl" && ok "merged records equal the whole run's" || bad "merged records differ"
cmp -s "$tmp/same/scenario.resolved.json" "$tmp/merged/scenario.resolved.json" && ok "merged resolved scenario equals the whole run's" ||
  bad "merged resolved scenario differs: $(diff "$tmp/same/scenario.resolved.json" "$tmp/merged/scenario.resolved.json" | head -6)"
check 0 "replay a plug-in trial from the merged run" "$kpam2" replay "$tmp/merged" insertion_plugin/1
expect_in "identical to the stored one" "the replay is byte-identical"
check 0 "the same with -j 2 and --isolate" "$kpam2" run "$tmp/same.json" --out "$tmp/iso" --quiet --render none -j 2 --isolate
cmp -s "$tmp/same/trials.jsonl" "$tmp/iso/trials.jsonl" && ok "byte-identical with -j 2 --isolate" || bad "-j 2 --isolate differs"
check 0 "the resolved scenario runs again" "$kpam2" validate "$tmp/same/scenario.resolved.json"

# Bad plug-ins at load: exit 2, the pointer, nothing written.
for spec in "missing:$tmp/nowhere.so:expected an existing file" "not_a_library:$tmp/same.json:cannot load the agent plug-in" \
            "wrong_abi:$wrong_abi:ABI version 99"; do
  IFS=: read -r name lib why <<<"$spec"
  scenario "$tmp/$name.json" '[{"name": "closed_loop", "trials": 1}, {"name": "mine", "trials": 1, "agent": {"plugin": "'"$lib"'"}}]'
  check 2 "a plug-in that is $name" "$kpam2" run "$tmp/$name.json" --out "$tmp/out_$name" --quiet
  expect_in "/methods/1/agent/plugin" "$name names the pointer"
  expect_in "$why" "$name says why"
  [ -e "$tmp/out_$name" ] && bad "$name wrote $tmp/out_$name" || ok "$name wrote nothing"
done
scenario "$tmp/bad_name.json" '[{"name": "closed_loop", "trials": 1, "agent": {"plugin": "'"$faulty"'"}}]'
check 2 "a plug-in under a built-in method's name" "$kpam2" validate "$tmp/bad_name.json"
expect_in "a name of its own" "the name rule"

# Misbehaving agents: records, and the run goes on.
scenario "$tmp/faulty.json" '[{"name": "closed_loop", "trials": 1},
  {"name": "fails_create", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "create"}}},
  {"name": "fails_step", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "step"}}},
  {"name": "returns_nan", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "nan"}}},
  {"name": "holds", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "none"}}},
  {"name": "gives_up", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "give_up"}}},
  {"name": "reads_inputs", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "inputs"}}}]'
check 0 "a run with misbehaving plug-ins finishes" "$kpam2" run "$tmp/faulty.json" --out "$tmp/faulty" --quiet --render none
for m in fails_create fails_step returns_nan; do
  grep "\"method\":\"$m\"" "$tmp/faulty/trials.jsonl" | grep -q '"failure":"agent_error"' && ok "$m: agent_error" ||
    bad "$m: $(grep "\"method\":\"$m\"" "$tmp/faulty/trials.jsonl" | cut -c1-300)"
done
grep '"method":"fails_step"' "$tmp/faulty/trials.jsonl" | grep -q "asked to fail at a step" && ok "the plug-in's message is the detail" ||
  bad "no message in the detail"
grep '"method":"holds"' "$tmp/faulty/trials.jsonl" | grep -q '"failure":"no_overlap"\|"failure":"timeout"\|"success":false' &&
  ok "an agent that only holds does not insert (physics decides)" || bad "holds: $(grep '"method":"holds"' "$tmp/faulty/trials.jsonl" | cut -c1-300)"
grep -q "agent error" "$tmp/faulty/table.md" && ok "table.md counts agent errors" || bad "table.md lacks agent errors"
"$py" - "$tmp/faulty/trials.jsonl" <<'PY' && ok "an agent that gives up ends its trial at once, scored by the physics" || bad "give_up"
import json, sys
r = [json.loads(l) for l in open(sys.argv[1]) if '"method":"gives_up"' in l][0]
sys.exit(0 if r["sim_time_s"] < 0.3 and r["failure"] != "agent_error" else 1)
PY
grep '"method":"reads_inputs"' "$tmp/faulty/trials.jsonl" | grep -q agent_error && bad "the optional inputs (joints, raw wrench) missing" ||
  ok "the agent gets the joint state and the raw wrist reading"

scenario "$tmp/segv.json" '[{"name": "closed_loop", "trials": 1},
  {"name": "segfaults", "trials": 1, "agent": {"plugin": "'"$faulty"'", "params": {"fail": "segv"}}}]'
check 0 "a plug-in that segfaults, under --isolate" "$kpam2" run "$tmp/segv.json" --out "$tmp/segv" --quiet --render none --isolate
grep '"method":"segfaults"' "$tmp/segv/trials.jsonl" | grep -q '"failure":"crash"' && ok "a crash record" ||
  bad "segfault: $(grep '"method":"segfaults"' "$tmp/segv/trials.jsonl" | cut -c1-300)"
grep '"method":"closed_loop"' "$tmp/segv/trials.jsonl" | grep -q '"success":true' && ok "the other method's trial is unharmed" ||
  bad "closed_loop trial: $(grep '"method":"closed_loop"' "$tmp/segv/trials.jsonl" | cut -c1-200)"
exit $fail
