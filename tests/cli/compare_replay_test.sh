#!/usr/bin/env bash
# kpam2 compare: a run against itself has no discordant pair (p = 1); against the same draws with
# detection noise the open loop's three successes become failures (3 pairs only A, p = 0.25); runs
# of another seed are refused (exit 2). kpam2 replay: a failed trial of a run made here is run again
# with its video, its record byte-identical to the stored one; a stored record changed by hand is
# reported with the key that differs (exit 1); bad trial ids are refused (exit 2).
# Usage: compare_replay_test.sh KPAM2 DATA_DIR
set -u
kpam2="$1"
data="$2"
. "$(dirname "$0")/test_lib.sh"

# Run A (no detection noise), B (the same draws with 1 mm / 1° of noise), S (another seed).
a_json="$data/scenarios/compare_small.json"
sed 's/"position_sigma_mm": 0, "orientation_sigma_deg": 0/"position_sigma_mm": 1, "orientation_sigma_deg": 1/g' "$a_json" > "$tmp/b.json"
sed 's/"seed": 5,/"seed": 6,/' "$a_json" > "$tmp/s.json"
cmp -s "$a_json" "$tmp/b.json" && bad "the noisy scenario is the same file as A"
cmp -s "$a_json" "$tmp/s.json" && bad "the other-seed scenario is the same file as A"
check 0 "run A" "$kpam2" run "$a_json" --out "$tmp/a" --quiet --render none
check 0 "run B (the same draws, with detection noise)" "$kpam2" run "$tmp/b.json" --out "$tmp/b" --quiet --render none
check 0 "run S (another seed)" "$kpam2" run "$tmp/s.json" --out "$tmp/s" --quiet --render none

check 0 "compare A with itself" "$kpam2" compare "$tmp/a" "$tmp/a"
expect_in "| Printed peg-hole | Our method (closed loop) | 3 | 0 | 0 | 0 | 3 | 3/3 (100%) | 3/3 (100%) | 44–100 % | 44–100 % | +0 [-56, +56] | 1 | no significant difference |" "closed loop against itself"
expect_in "| Printed peg-hole | Open-loop baseline | 3 | 3 | 0 | 0 | 0 | 0/3 (0%) | 0/3 (0%) | 0–56 % | 0–56 % | +0 [-56, +56] | 1 | no significant difference |" "open loop against itself"
expect_in "3 pairs, 0 discordant" "no discordant pair against itself"
case "$out" in *"p = 1 ("*) ok "p = 1 against itself" ;; *) bad "compare A A: no 'p = 1': $out" ;; esac

check 0 "compare A with B, --out" "$kpam2" compare "$tmp/a" "$tmp/b" --out "$tmp/cmp/ab.md"
expect_in "| Printed peg-hole | Our method (closed loop) | 3 | 0 | 0 | 0 | 3 | 3/3 (100%) | 3/3 (100%) | 44–100 % | 44–100 % | +0 [-56, +56] | 1 |" "closed loop: both fail"
expect_in "| Printed peg-hole | Open-loop baseline | 3 | 0 | 3 | 0 | 0 | 0/3 (0%) | 3/3 (100%) | 0–56 % | 44–100 % | +100 [+21, +100] | 0.25 |" "open loop: only A succeeds, exact p"
expect_in "| A succeeds | 0 | 3 |" "the open loop's 2×2 table"
[ -s "$tmp/cmp/ab.md" ] && grep -qF "| Open-loop baseline | 3 | 0 | 3 | 0 | 0 |" "$tmp/cmp/ab.md" && ok "--out wrote the comparison" || bad "--out did not write the comparison"
check 0 "compare B with A (the other way round)" "$kpam2" compare "$tmp/b" "$tmp/a"
expect_in "| Open-loop baseline | 3 | 0 | 0 | 3 | 0 | 3/3 (100%) | 0/3 (0%) | 44–100 % | 0–56 % | -100 [-100, -21] | 0.25 |" "swapped runs swap the discordant counts"

check 2 "compare runs of different seeds is refused" "$kpam2" compare "$tmp/a" "$tmp/s"
expect_in "not the same draws" "refusal says why"
expect_in "$tmp/s/trials.jsonl" "refusal names the file"
check 2 "compare with a directory without trials" "$kpam2" compare "$tmp/a" "$tmp/nowhere"
check 2 "compare needs two directories" "$kpam2" compare "$tmp/a"

# Replay a failed trial: byte-identical record, the MP4 and keyframes beside it, and the log.
grep -qF '"id":"open_loop/1",' "$tmp/b/trials.jsonl" && grep -F '"id":"open_loop/1",' "$tmp/b/trials.jsonl" | grep -qF '"success":false' \
  && ok "open_loop/1 of B failed" || bad "open_loop/1 of B did not fail: the replay test wants a failure"
check 0 "replay a failed trial" "$kpam2" replay "$tmp/b" open_loop/1 --log
expect_in "identical to the stored one" "replay says identical"
r="$tmp/b/replay/open_loop_1"
[ -s "$r/open_loop_1.mp4" ] && ok "replay wrote the MP4" || bad "replay wrote no $r/open_loop_1.mp4"
for f in open_loop_1_first.png open_loop_1_last.png open_loop_1.csv; do
  [ -s "$r/$f" ] && ok "replay wrote $f" || bad "replay wrote no $r/$f"
done
grep -F '"id":"open_loop/1",' "$tmp/b/trials.jsonl" | cmp -s - "$r/trial.jsonl" && ok "replay's trial.jsonl is the stored line" \
  || bad "replay's trial.jsonl differs from the stored line"
check 0 "replay with --render none" "$kpam2" replay "$tmp/b" open_loop/1 --render none
[ -e "$r/open_loop_1.mp4" ] && bad "a replay without renders left the previous MP4" || ok "a new replay starts from an empty directory"

# A stored record that does not match: exit 1, the key named.
cp -r "$tmp/a" "$tmp/t"
sed -i '/"id":"open_loop\/2",/s/"final_lateral_mm":[-0-9.]*/"final_lateral_mm":99.0000/' "$tmp/t/trials.jsonl"
check 1 "replay of a changed record says so" "$kpam2" replay "$tmp/t" open_loop/2 --render none
expect_in "NOT identical" "replay says not identical"
expect_in "final_lateral_mm" "replay names the first differing key"

check 2 "replay of a trial the scenario does not have" "$kpam2" replay "$tmp/b" open_loop/3
expect_in "open_loop/3" "names the id"
check 2 "replay of a malformed trial id" "$kpam2" replay "$tmp/b" open_loop
check 2 "replay of a directory that is not a run" "$kpam2" replay "$tmp/nowhere" open_loop/0
[ -e "$tmp/nowhere" ] && bad "replay of a missing directory created it"

exit $fail
