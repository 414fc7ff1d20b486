#!/usr/bin/env bash
# Quick start, part 2: install what is missing, build everything (library, CLI, tests, benches)
# and run the test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
cd build
# The "slow" label (schema and bad-input sweeps through the CLI) runs in .ci/run; set
# KPAM2_ALL_TESTS=1 to include it here.
if [ "${KPAM2_ALL_TESTS:-0}" = 1 ]; then
  ctest --output-on-failure -j"${KPAM2_JOBS:-2}" --timeout 900
else
  ctest --output-on-failure -j"${KPAM2_JOBS:-2}" --timeout 900 -LE slow
fi
