#!/usr/bin/env bash
# Configures and builds kpam2 in build/ (Release). Extra arguments are build targets.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
JOBS="${KPAM2_JOBS:-2}"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${KPAM2_CMAKE_ARGS:-} >/dev/null
if [ $# -gt 0 ]; then
  for t in "$@"; do cmake --build build -j"$JOBS" --target "$t"; done
else
  cmake --build build -j"$JOBS"
fi
