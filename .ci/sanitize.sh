#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer, in build-asan/.
set -euo pipefail
cd "$(dirname "$0")/.."
# Sanitizers: the unit tests (benchmarks off; the CLI shell tests are covered above) in a separate
# build tree.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DKPAM2_SANITIZE=ON -DKPAM2_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"${KPAM2_JOBS:-2}"
(cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --output-on-failure -j"${KPAM2_JOBS:-2}" --timeout 900 -LE slow -E "sweep_test|cli_test")
echo "sanitize: passed"
