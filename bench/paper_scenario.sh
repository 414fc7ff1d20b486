#!/usr/bin/env bash
# Times the whole paper peg-hole scenario (45 closed-loop, 20 open-loop, 45 pose trials) end to end.
# Target: under 60 s on the 2-core development machine. Usage: bench/paper_scenario.sh [-j N]
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${1:--j}"; n="${2:-2}"
out=$(mktemp -d)
start=$(date +%s.%N)
build/kpam2 run scenarios/paper/peg_hole.json --out "$out" --quiet "$jobs" "$n" >/dev/null
end=$(date +%s.%N)
awk -v s="$start" -v e="$end" -v n="$n" 'BEGIN { printf "paper peg-hole scenario: %.1f s wall with %s threads\n", e - s, n }'
sed -n '5,7p' "$out/table.md"
rm -rf "$out"
