#!/usr/bin/env bash
# kpam2 sweep through the CLI, on 3 points × 2 methods (2 trials each): every point is an ordinary
# run directory (kpam2 run on its scenario.json gives the same trials); a sweep killed with kill -9
# mid-way (plus a torn last line) and resumed, one stopped by SIGINT and resumed by the command it
# prints, and one sharded over 3 and merged with kpam2 merge, give the same sweep.csv and trials
# as an uninterrupted one; the sweep directory is locked; xF scales a range or a whole block;
# a grid over two keys gives a heat map; kpam2 report has a sweep section; bad input is exit 2 and
# writes nothing (a bad value names the point and the pointer).
# Usage: param_sweep_test.sh KPAM2 DATA_DIR
set -u
kpam2="$1"
data="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
scenario="$data/scenarios/sweep_points.json"
vary=(--vary /hole/clearance_mm=0.2,0.5,x5)
. "$(dirname "$0")/test_lib.sh"
lines() { [ -f "$1" ] && wc -l < "$1" || echo 0; }
all_lines() { cat "$1"/points/*/trials.jsonl 2>/dev/null | wc -l; }
same_sweep() {  # dir_a dir_b description: sweep.csv and every point's trials.jsonl byte-identical
  local a="$1" b="$2" what="$3" p
  cmp -s "$a/sweep.csv" "$b/sweep.csv" && ok "$what: sweep.csv byte-identical" || bad "$what: sweep.csv differs"
  cmp -s "$a/sweep.md" "$b/sweep.md" && ok "$what: sweep.md byte-identical" || bad "$what: sweep.md differs"
  for p in "$a"/points/*/; do
    p=$(basename "$p")
    cmp -s "$a/points/$p/trials.jsonl" "$b/points/$p/trials.jsonl" || bad "$what: points/$p/trials.jsonl differs"
  done
}

# The reference: uninterrupted, one thread.
check 0 "reference sweep" "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/ref" --quiet
points=$(ls "$tmp/ref/points" | wc -l)
[ "$points" -eq 3 ] && ok "3 point directories" || bad "$points point directories"
[ "$(lines "$tmp/ref/sweep.csv")" -eq 7 ] && ok "sweep.csv: header + 3 points × 2 methods" || bad "sweep.csv: $(cat "$tmp/ref/sweep.csv")"
head -n 1 "$tmp/ref/sweep.csv" | grep -q '^point,method,failures,trials,rate,wilson_lo,wilson_hi,/hole/clearance_mm$' &&
  ok "sweep.csv header" || bad "sweep.csv header: $(head -n 1 "$tmp/ref/sweep.csv")"
[ "$(all_lines "$tmp/ref")" -eq 12 ] && ok "12 trials over the points" || bad "$(all_lines "$tmp/ref") trials"
last=$(ls "$tmp/ref/points" | tail -n 1)
grep -q '"clearance_mm": 1.0' "$tmp/ref/points/$last/scenario.json" && ok "x5 scaled 0.2 mm to 1.0 mm ($last)" ||
  bad "x5: $(grep clearance_mm "$tmp/ref/points/$last/scenario.json")"
[ -s "$tmp/ref/points/$last/table.md" ] && [ -s "$tmp/ref/points/$last/scenario.resolved.json" ] &&
  ok "a point is a run directory (table.md, scenario.resolved.json)" || bad "point directory incomplete"
check 0 "kpam2 run on a point's scenario.json" "$kpam2" run "$tmp/ref/points/$last/scenario.json" --out "$tmp/direct" --quiet
cmp -s "$tmp/direct/trials.jsonl" "$tmp/ref/points/$last/trials.jsonl" && ok "… gives the point's trials.jsonl" ||
  bad "kpam2 run on the point's scenario differs from the point"

# kill -9 mid-way (in the second point), a torn last line, then --resume.
"$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/killed" -j 2 --quiet >/dev/null 2>&1 &
pid=$!
while [ "$(all_lines "$tmp/killed")" -lt 1 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.02; done
check 2 "a second sweep into a directory being swept" "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/killed" --resume --quiet
expect_in "another kpam2 process" "the sweep directory is locked"
while [ "$(all_lines "$tmp/killed")" -lt 5 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.02; done
if kill -9 "$pid" 2>/dev/null; then
  wait "$pid" 2>/dev/null
  n=$(all_lines "$tmp/killed")
  [ "$n" -lt 12 ] && ok "killed with kill -9 after $n of 12 trials" || bad "kill -9 came too late ($n trials)"
  [ -e "$tmp/killed/sweep.csv" ] && bad "a killed sweep has sweep.csv" || ok "a killed sweep has no sweep.csv"
  for p in "$tmp"/killed/points/*/; do
    if [ "$(lines "$p/trials.jsonl")" -lt 4 ]; then
      printf '{"id":"open_loop/1","trial":1,"task":"peg_h' >>"$p/trials.jsonl"
      break
    fi
  done
  check 0 "--resume after kill -9" "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/killed" -j 2 --resume
  expect_in "torn last line" "resume warns about the torn line"
  same_sweep "$tmp/ref" "$tmp/killed" "killed + resumed vs uninterrupted"
else
  bad "the sweep finished before it could be killed"
fi

# SIGINT: the trials in flight finish, the resume command is printed (exit 130) and completes it.
"$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/int" >/dev/null 2>"$tmp/int.err" &
pid=$!
while [ "$(all_lines "$tmp/int")" -lt 2 ] && kill -0 "$pid" 2>/dev/null; do sleep 0.02; done
kill -INT "$pid" 2>/dev/null
wait "$pid"
code=$?
out=$(cat "$tmp/int.err")
[ "$code" -eq 130 ] && ok "SIGINT exits 130" || bad "SIGINT: exit $code, want 130; stderr: $out"
resume_cmd=$(grep -A1 "Resume with:" "$tmp/int.err" | tail -n 1)
case "$resume_cmd" in
  *" sweep "*"--vary /hole/clearance_mm=0.2,0.5,x5"*"--out $tmp/int"*"--resume"*) ok "the resume command: $resume_cmd" ;;
  *) bad "resume command looks wrong: '$resume_cmd'" ;;
esac
check 0 "the printed resume command" eval "$resume_cmd"
same_sweep "$tmp/ref" "$tmp/int" "interrupted + resumed vs uninterrupted"

# Sharded over 3 (two at a time), merged with kpam2 merge.
for i in 0 1 2; do
  "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/shard_$i" --shard "$i/3" --quiet >/dev/null 2>&1 &
  [ "$i" -ne 1 ] && { wait || bad "a shard failed"; }
done
grep -q '"shard": "1/3"' "$tmp/shard_1/sweep.json" && ok "sweep.json of shard 1/3 records it" || bad "shard not in sweep.json"
check 2 "merge with a shard missing" "$kpam2" merge "$tmp/shard_0" "$tmp/shard_1" --out "$tmp/m_part"
expect_in "--allow-partial" "missing trials"
[ -e "$tmp/m_part/sweep.json" ] || [ -n "$(ls "$tmp/m_part/points" 2>/dev/null)" ] && bad "a refused merge wrote" ||
  ok "a refused merge writes nothing"
check 2 "merge a sweep with a run" "$kpam2" merge "$tmp/shard_0" "$tmp/direct" --out "$tmp/m_mixed"
expect_in "some directories hold sweeps" "mixed inputs"
check 0 "merge the 3 shards" "$kpam2" merge "$tmp/shard_2" "$tmp/shard_0" "$tmp/shard_1" --out "$tmp/merged"
same_sweep "$tmp/ref" "$tmp/merged" "sharded + merged vs single sweep"

# Resume and refusals.
check 0 "--resume of a finished sweep" "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/ref" --resume --quiet
same_sweep "$tmp/killed" "$tmp/ref" "finished sweep resumed"
check 2 "a sweep into a sweep without --resume" "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/ref" --quiet
expect_in "--resume" "suggests --resume"
check 2 "--resume with other values" "$kpam2" sweep "$scenario" --vary /hole/clearance_mm=0.2,0.3 --out "$tmp/ref" --resume
expect_in "cannot resume" "another sweep"
check 2 "--resume of shard 0/3 as 1/3" "$kpam2" sweep "$scenario" "${vary[@]}" --out "$tmp/shard_0" --shard 1/3 --resume
check 2 "a bad value" "$kpam2" sweep "$scenario" --vary /hole/clearance_mm=0.2,-1 --out "$tmp/never"
expect_in "sweep point 1 (/hole/clearance_mm=-1)" "names the point"
expect_in "at /hole/clearance_mm" "names the pointer"
check 2 "an unknown pointer" "$kpam2" sweep "$scenario" --vary /hole/clearence_mm=1,2 --out "$tmp/never"
expect_in "/hole/clearence_mm" "names the pointer"
check 2 "--zip with unequal counts" "$kpam2" sweep "$scenario" --vary /hole/clearance_mm=1,2 --vary /force_limit_N=30 --zip --out "$tmp/never"
check 2 "xF on a string" "$kpam2" sweep "$scenario" --vary /task=x2 --out "$tmp/never"
check 2 "no value" "$kpam2" sweep "$scenario" --vary /hole/clearance_mm= --out "$tmp/never"
[ -e "$tmp/never" ] && bad "bad input wrote $tmp/never" || ok "bad input writes nothing"

# A grid over two keys (xF on a block), its plots and the report.
tiny="$data/scenarios/tiny.json"
check 0 "a 2 × 2 grid" "$kpam2" sweep "$tiny" --vary /perception=x0,x2 --vary /force_limit_N=30,40 --out "$tmp/grid" --render none --quiet
[ "$(lines "$tmp/grid/sweep.csv")" -eq 9 ] && ok "4 points × 2 methods" || bad "grid sweep.csv: $(cat "$tmp/grid/sweep.csv")"
p=$(ls -d "$tmp"/grid/points/2_*)
grep -q '"position_sigma_mm": 1.0' "$p/scenario.json" && ok "x2 doubled the 0.5 mm detection noise ($(basename "$p"))" ||
  bad "x2 on /perception: $(grep position_sigma_mm "$p/scenario.json")"
check 0 "plot_sweep.py on the grid" "$py" "$root/scripts/plot_sweep.py" "$tmp/grid"
for f in sweep_perception.png sweep_force_limit_N.png sweep_heatmap.png; do
  [ -s "$tmp/grid/plots/$f" ] && ok "plots/$f" || bad "no plots/$f"
done
check 0 "plot_sweep.py on the 1-key sweep" "$py" "$root/scripts/plot_sweep.py" "$tmp/ref"
[ -s "$tmp/ref/plots/sweep_hole_clearance_mm.png" ] && ok "plots/sweep_hole_clearance_mm.png" || bad "no 1-key plot"
check 0 "kpam2 report on a sweep" "$kpam2" report "$tmp/grid"
html="$tmp/grid/report.html"
grep -q 'id="sweep"' "$html" && grep -q "Sweep of tiny" "$html" && ok "report.html has the sweep section" ||
  bad "no sweep section in report.html"
[ "$(grep -o '<img ' "$html" | wc -l)" -eq 3 ] && ok "report.html shows the 3 plots" || bad "report images: $(grep -o '<img ' "$html" | wc -l)"
# A --zip sweep of one method (--methods): one plot against the first key, a reference line, the
# study's SUMMARY section made from the numbers.
check 0 "a zip sweep of the open loop" "$kpam2" sweep "$tiny" --methods open_loop --zip \
  --vary /perception/grasped/position_sigma_mm=0,2 --vary /perception/fixture/position_sigma_mm=0,2 \
  --out "$tmp/zip" --render none --quiet
[ "$(lines "$tmp/zip/sweep.csv")" -eq 3 ] && ok "2 points × 1 method" || bad "zip sweep.csv: $(cat "$tmp/zip/sweep.csv")"
check 0 "plot_sweep.py on the zip, with a reference" "$py" "$root/scripts/plot_sweep.py" "$tmp/zip" --reference "paper=0.5"
[ "$(ls "$tmp/zip/plots" | wc -l)" -eq 1 ] && [ -s "$tmp/zip/plots/sweep_perception_grasped_position_sigma_mm.png" ] &&
  ok "one plot for the zip" || bad "zip plots: $(ls "$tmp/zip/plots")"
check 0 "sweep_summary.py" "$py" "$root/scripts/sweep_summary.py" "$tmp/zip" --title "tiny zip" --reference open_loop=0.5
grep -q "open loop fails [0-9]/1 → [0-9]/1" <<<"$out" && ok "the summary's sentence gives the counts" || bad "summary: $out"
# A directory of studies: each sweep's section and plots in one report, loaded by Chromium.
mkdir -p "$tmp/studies"
cp -r "$tmp/grid" "$tmp/zip" "$tmp/studies/"
printf '# What the studies show\n\nThe grid changes nothing.\n' > "$tmp/studies/SUMMARY.md"
printf '## Paired comparison of two runs\n\n| Task | p |\n|---|---|\n| Printed peg-hole | 0.25 |\n' > "$tmp/studies/zip/compare.md"
check 0 "kpam2 report on a directory of sweeps" "$kpam2" report "$tmp/studies"
html="$tmp/studies/report.html"
[ "$(grep -c 'class="sweep"' "$html")" -eq 2 ] && ok "two sweep sections" || bad "sweep sections: $(grep -c 'class="sweep"' "$html")"
grep -q 'id="summary"' "$html" && grep -q "The grid changes nothing." "$html" && ok "the directory's SUMMARY.md comes first" ||
  bad "no summary section"
grep -q "<td>0.25</td>" "$html" && ok "a sweep's compare.md is in its section" || bad "no compare.md table in the report"
images=$(grep -o '<img ' "$html" | wc -l)
[ "$images" -eq 4 ] && ok "4 plots (3 of the grid, 1 of the zip)" || bad "studies report images: $images"
if command -v chromium >/dev/null; then
  dom=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run --disable-extensions \
    --virtual-time-budget=5000 --dump-dom "file://$html" 2>/dev/null)
  grep -q "data-images-loaded=\"$images\"" <<<"$dom" && ok "chromium loaded all $images plots" ||
    bad "chromium loaded $(grep -o 'data-images-loaded="[0-9]*"' <<<"$dom") of $images"
else
  bad "chromium is not installed (scripts/setup.sh installs it)"
fi
check 2 "plot_sweep.py on a missing directory" "$py" "$root/scripts/plot_sweep.py" "$tmp/nowhere"
exit $fail
