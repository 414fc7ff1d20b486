#!/usr/bin/env bash
# kpam2 report: a tiny run with its gallery and plots becomes report.html, which headless
# Chromium (Debian's chromium, no network) loads with every table and every image; a directory
# without runs is exit 2 and writes nothing.
set -u
kpam2="$1"
data="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { echo "FAIL: $1"; fail=1; }
"$kpam2" run "$data/scenarios/tiny.json" --out "$tmp/run" --quiet >/dev/null || bad "run"
"$kpam2" gallery "$data/scenarios/tiny.json" --out "$tmp/run/gallery" >/dev/null || bad "gallery"
"$py" "$root/scripts/plot_results.py" "$tmp/run" --out "$tmp/run/plots" >/dev/null || bad "plots"
"$kpam2" report "$tmp/run" >/dev/null || bad "report"
html="$tmp/run/report.html"
[ -s "$html" ] && echo "ok: report.html written" || bad "no report.html"
images=$(grep -o "<img " "$html" | wc -l)
[ "$images" -ge 7 ] && echo "ok: $images images (keyframes, plot, gallery)" || bad "only $images images"
command -v chromium >/dev/null || { bad "chromium is not installed (scripts/setup.sh installs it)"; exit 1; }
dom=$(timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run --disable-extensions \
  --virtual-time-budget=5000 --dump-dom "file://$html" 2>/dev/null)
tables=$(grep -o "<table" <<<"$dom" | wc -l)
[ "$tables" -ge 5 ] && echo "ok: chromium sees $tables tables" || bad "chromium sees $tables tables"
grep -q "Printed peg-hole" <<<"$dom" && echo "ok: Table I is there" || bad "no Table I row"
grep -q "data-images-loaded=\"$images\"" <<<"$dom" && echo "ok: chromium loaded all $images images" ||
  bad "chromium loaded $(grep -o 'data-images-loaded="[0-9]*"' <<<"$dom") of $images images"
mkdir -p "$tmp/empty"
"$kpam2" report "$tmp/empty" >/dev/null 2>&1
[ $? -eq 2 ] && [ ! -e "$tmp/empty/report.html" ] && echo "ok: no runs, exit 2, nothing written" || bad "empty directory"
exit $fail
