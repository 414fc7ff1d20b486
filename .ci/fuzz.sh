#!/usr/bin/env bash
# Fuzzes the scenario parser (LoadScenario) with libFuzzer + ASan/LSan + UBSan: builds the target
# fuzz/scenario_fuzz in the sanitizer tree (KPAM2_FUZZ_BUILD, default build-asan/, configured as in
# .ci/sanitize.sh when missing), seeds the corpus from every JSON file under scenarios/ and
# tests/data/ (and fuzz/seed_*.json), runs for FUZZ_SECONDS (default 150) and fails on any finding
# (a crash, a leak, UB, an exception other than kpam2::InputError, a slow input). Findings are kept
# in $KPAM2_FUZZ_BUILD/fuzz/findings/, libFuzzer's log in $KPAM2_FUZZ_BUILD/fuzz/fuzz.log.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-150}"
jobs="${KPAM2_JOBS:-2}"
tree="${KPAM2_FUZZ_BUILD:-build-asan}"

if [ ! -f "$tree/CMakeCache.txt" ]; then
  scripts/setup.sh sanitize
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$tree" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
    -DKPAM2_SANITIZE=ON -DKPAM2_BUILD_FUZZ=ON -DKPAM2_BUILD_BENCH=OFF >/dev/null
fi
cmake --build "$tree" -j"$jobs" --target scenario_fuzz

work="$tree/fuzz"
corpus="$work/corpus"      # grows across runs
seeds="$work/seeds"        # rebuilt each run from the tree
findings="$work/findings"
rm -rf "$seeds" "$findings"
mkdir -p "$corpus" "$seeds" "$findings"
n=0
while IFS= read -r -d '' f; do
  cp "$f" "$seeds/$(echo "$f" | tr '/' '_')"
  n=$((n + 1))
done < <(find scenarios tests/data fuzz -name '*.json' -type f -print0)
echo "fuzz: $n seeds, ${seconds} s"

status=0
log="$work/fuzz.log"
ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" LSAN_OPTIONS="suppressions=$PWD/.ci/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
  "$tree/fuzz/scenario_fuzz" "$corpus" "$seeds" -dict=fuzz/scenario.dict -max_total_time="$seconds" \
  -max_len=16384 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$findings/" \
  >"$log" 2>&1 || status=$?
if [ "$status" -ne 0 ] || [ -n "$(ls -A "$findings")" ]; then
  tail -n 60 "$log" >&2
  echo "fuzz: FINDING (exit $status), log in $log; reproduce with: $tree/fuzz/scenario_fuzz $findings/<file>" >&2
  ls -l "$findings" >&2
  exit 1
fi
grep -E "INITED|DONE|^stat::" "$log"
echo "fuzz: no findings"
