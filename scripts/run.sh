#!/usr/bin/env bash
# Quick start, part 1: install what is missing, build Release, run the default job and print its
# table. Until a task exists the default job is the platform demo (`kpam2 demo`).
# Usage: scripts/run.sh [kpam2 arguments…]   (default: demo --out results/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh kpam2
if [ $# -eq 0 ]; then
  set -- demo --out results/demo
fi
exec build/kpam2 "$@"
