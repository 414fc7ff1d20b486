#!/usr/bin/env bash
# Fuzzes the scenario parser (LoadScenario) with libFuzzer + ASan/LSan + UBSan (fuzz/): builds
# fuzz/ in build-fuzz/ with clang, seeds the corpus from every JSON file under scenarios/ and
# tests/data/ (and fuzz/seed_*.json), runs for FUZZ_SECONDS (default 120) and fails on any finding
# (a crash, a leak, UB, an exception other than kpam2::InputError, a slow input). Findings are kept
# in build-fuzz/findings/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${FUZZ_SECONDS:-120}"
jobs="${KPAM2_JOBS:-2}"

command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (Debian: clang-14, libclang-rt-14-dev)" >&2; exit 1; }
CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz -j"$jobs"

corpus=build-fuzz/corpus      # grows across runs
seeds=build-fuzz/seeds        # rebuilt each run from the tree
findings=build-fuzz/findings
rm -rf "$seeds" "$findings"
mkdir -p "$corpus" "$seeds" "$findings"
n=0
while IFS= read -r -d '' f; do
  cp "$f" "$seeds/$(echo "$f" | tr '/' '_')"
  n=$((n + 1))
done < <(find scenarios tests/data fuzz -name '*.json' -type f -print0)
echo "fuzz: $n seeds, ${seconds} s"

status=0
log=build-fuzz/fuzz.log
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  build-fuzz/scenario_fuzz "$corpus" "$seeds" -dict=fuzz/scenario.dict -max_total_time="$seconds" \
  -max_len=16384 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$findings/" \
  >"$log" 2>&1 || status=$?
if [ "$status" -ne 0 ] || [ -n "$(ls -A "$findings")" ]; then
  tail -n 60 "$log" >&2
  echo "fuzz: FINDING (exit $status), log in $log; reproduce with: build-fuzz/scenario_fuzz $findings/<file>" >&2
  ls -l "$findings" >&2
  exit 1
fi
grep -E "INITED|DONE|^stat::" "$log"
echo "fuzz: no findings"
