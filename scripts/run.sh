#!/usr/bin/env bash
# Quick start, part 1: install what is missing, build Release, run the default scenario and print
# its table (the short peg-hole run: both methods, two pegs, under two minutes).
# Usage: scripts/run.sh [SCENARIO.json [kpam2 run options…]]
#        scripts/run.sh demo            the platform demo instead
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh kpam2
if [ "${1:-}" = "demo" ]; then
  shift
  exec build/kpam2 demo --out results/demo "$@"
fi
scenario="${1:-scenarios/smoke/peg_hole_short.json}"
[ $# -gt 0 ] && shift
name=$(basename "$scenario" .json)
# A re-run replaces the previous results, unless the caller asks to resume them.
case " $* " in *" --resume "*) ;; *) set -- "$@" --overwrite ;; esac
exec build/kpam2 run "$scenario" --out "results/$name" "$@"
