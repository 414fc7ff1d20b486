#!/usr/bin/env bash
# Quick start, part 2: install what is missing, build everything (library, CLI, tests, benches)
# and run the test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
cd build
ctest --output-on-failure -j"${KPAM2_JOBS:-2}" --timeout 600
