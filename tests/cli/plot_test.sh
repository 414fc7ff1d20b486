#!/usr/bin/env bash
# scripts/plot_results.py on a tiny run with logs: both figures are written; a missing directory
# is exit 2. Uses Debian's python3 (python3-matplotlib from scripts/setup.sh).
set -u
kpam2="$1"
data="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
"$kpam2" run "$data/scenarios/tiny.json" --out "$tmp/run" --quiet --log all --render none >/dev/null || { echo "FAIL: run"; exit 1; }
"$py" "$root/scripts/plot_results.py" "$tmp/run" --out "$tmp/plots" || { echo "FAIL: plot_results.py"; fail=1; }
for f in failure_rates.png forces.png; do
  [ -s "$tmp/plots/$f" ] && echo "ok: $f" || { echo "FAIL: no $f"; fail=1; }
done
"$py" "$root/scripts/plot_results.py" "$tmp/nowhere" --out "$tmp/p2" 2>/dev/null
[ $? -eq 2 ] && echo "ok: a missing directory is exit 2" || { echo "FAIL: missing directory not exit 2"; fail=1; }
exit $fail
