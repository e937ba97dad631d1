#!/usr/bin/env bash
# The README's two set-up commands:
#   bash tools/setup.sh run    installs, builds, and runs the main job on the embedded data
#   bash tools/setup.sh test   installs, builds, and runs the whole test suite
# Options after the verb: --sanitize (ASan+UBSan build in build-asan/), --no-install,
# --no-fuzz (test: skip the fuzz smoke that follows the test suite).
set -euo pipefail
cd "$(dirname "$0")/.."

verb="${1:-}"
shift || true
sanitize=0
install=1
fuzz=1
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    --no-install) install=0 ;;
    --no-fuzz) fuzz=0 ;;
    *) echo "setup.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done
case "$verb" in run|test) ;; *) echo "usage: bash tools/setup.sh run|test [--sanitize] [--no-install] [--no-fuzz]" >&2; exit 2 ;; esac

if [ "$install" = 1 ]; then bash tools/install-deps.sh; fi

jobs=$(nproc)
build=build
cmake_args=(-DCMAKE_BUILD_TYPE=Release)
if [ "$sanitize" = 1 ]; then
  build=build-asan
  cmake_args=(-DCMAKE_BUILD_TYPE=RelWithDebInfo -DPROBGRASP_SANITIZE=ON -DPROBGRASP_BUILD_BENCH=OFF)
fi
# Debian's python3 for CMake helpers (rosbag_storage's find module runs Python).
cmake -S . -B "$build" -DPython3_EXECUTABLE=/usr/bin/python3 "${cmake_args[@]}"
cmake --build "$build" -j "$jobs"

if [ "$verb" = test ]; then
  ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 600
  # Fuzz smoke (issue 19, fuzz/README.md): every libFuzzer harness on its seed corpus, built
  # with clang in build-fuzz/; a crash, hang or sanitizer report fails the run. Fixed seed and
  # run count (capped at 20 s per harness), so the smoke tries the same inputs on every
  # machine (a slower one a prefix of them): the long runs are documented, not part of CI.
  if [ "$fuzz" = 1 ] && [ "$sanitize" = 0 ]; then
    PROBGRASP_FUZZ_RUNS="${PROBGRASP_FUZZ_RUNS:-3000}" PROBGRASP_FUZZ_SEED=1 PROBGRASP_FUZZ_JOBS="$jobs" \
      bash tools/fuzz.sh 20
  fi
else
  "$build/bin/probgrasp" eval --jobs "$jobs"
fi
