#!/usr/bin/env bash
# Physical sanity of small parameter sweeps (kpam2 sweep, the same draws at every point):
#  1. peg-hole, open loop with the paper's noise: the failure rate does not fall as the hole's
#     clearance shrinks (4 → 1 → 0.2 mm), and it does rise from 4 mm to 0.2 mm;
#  2. peg-hole, closed loop: at zero detection noise and zero grasp perturbation (x0) the failure
#     rate is no higher than at the paper's magnitudes (x1), and that no higher than at twice
#     them (x2).
# Usage: sweep_sanity_test.sh KPAM2 DATA_DIR
set -u
kpam2="$1"
data="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "ok: $1"; }
bad() { echo "FAIL: $1"; fail=1; }
# The failure rates of `method` in DIR/sweep.csv, in point order, one per line.
rates() { awk -F, -v m="$2" 'NR > 1 && $2 == m {print $5}' "$1/sweep.csv"; }
# Whether the numbers on stdin never fall.
non_decreasing() { awk 'NR > 1 && $1 < prev {bad = 1} {prev = $1} END {exit bad}'; }

if "$kpam2" sweep "$data/scenarios/sanity_open_loop.json" --vary /hole/clearance_mm=4,1,0.2 --out "$tmp/ol" \
    -j 2 --render none --quiet >"$tmp/ol.out" 2>&1; then
  r=$(rates "$tmp/ol" open_loop | tr '\n' ' ')
  echo "open-loop failure rate at clearance 4, 1, 0.2 mm: $r"
  rates "$tmp/ol" open_loop | non_decreasing && ok "open loop: no fall as the clearance shrinks" ||
    bad "open loop: the failure rate falls as the clearance shrinks: $r"
  set -- $r
  awk -v a="$1" -v c="$3" 'BEGIN {exit !(c > a)}' && ok "open loop: more failures at 0.2 mm than at 4 mm" ||
    bad "open loop: no more failures at 0.2 mm than at 4 mm: $r"
else
  bad "open-loop clearance sweep: $(cat "$tmp/ol.out")"
fi

if "$kpam2" sweep "$data/scenarios/sanity_closed_loop.json" --vary /grasp=x0,x1,x2 --vary /perception=x0,x1,x2 --zip \
    --out "$tmp/cl" -j 2 --render none --quiet >"$tmp/cl.out" 2>&1; then
  r=$(rates "$tmp/cl" closed_loop | tr '\n' ' ')
  echo "closed-loop failure rate at x0, x1 (the paper's), x2 noise and perturbation: $r"
  rates "$tmp/cl" closed_loop | non_decreasing &&
    ok "closed loop: zero noise and perturbation no worse than the paper's, the paper's no worse than twice" ||
    bad "closed loop: the failure rate falls with more noise and perturbation: $r"
else
  bad "closed-loop noise sweep: $(cat "$tmp/cl.out")"
fi
exit $fail
