#!/usr/bin/env bash
# The sanitizer step of CI: one clang build tree, build-asan/, with AddressSanitizer (+ LeakSanitizer)
# and UndefinedBehaviorSanitizer at -O1 (every report fatal), benchmarks off, that builds the unit
# tests and — its libraries instrumented for coverage as well — the libFuzzer target of the
# scenario parser. Runs the unit tests (the CLI shell tests and the slow sweeps stay with the
# Release build), then .ci/fuzz.sh on the same tree. Leak reports from third-party code are
# suppressed by .ci/lsan.supp (each entry says why); nothing of ours is.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
stamp() { echo "sanitize: $1 at $(( $(date +%s) - start )) s"; }
jobs="${KPAM2_JOBS:-2}"
scripts/setup.sh sanitize

CC=clang-14 CXX=clang++-14 cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
  -DKPAM2_SANITIZE=ON -DKPAM2_BUILD_FUZZ=ON -DKPAM2_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
stamp "build-asan built"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export LSAN_OPTIONS="suppressions=$PWD/.ci/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
(cd build-asan && ctest --output-on-failure -j"$jobs" --timeout 900 -LE slow -E "^(cli_test|sweep_test|isolate_test|plot_test|report_test|param_sweep_test|sweep_sanity_test|compare_replay_test|plugin_test|process_agent_test)$")
stamp "unit tests passed under ASan + UBSan"

KPAM2_FUZZ_BUILD=build-asan .ci/fuzz.sh
stamp "fuzzing done"
echo "sanitize: passed"
