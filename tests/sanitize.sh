#!/usr/bin/env bash
# sanitize.sh: the test suite under AddressSanitizer + UndefinedBehaviorSanitizer.
# Configures and builds the "asan" preset (GCC, Debug, -fsanitize=address,
# undefined, fault injection compiled in) in build/asan and runs
# `ctest --preset asan`; the preset's environment sets ASAN/UBSAN options and
# LSAN_OPTIONS=suppressions=tests/lsan.supp (Mesa/llvmpipe frames only).
# Arguments go to ctest (e.g. -R core, -L server). docs/reliability.md has
# what it covers and the figures of a run.
#
# Excluded (each for a reason, none for a finding):
#   deploy.*   the container test builds an image with the release preset;
#              it runs no sanitized code.
set -euo pipefail
cd "$(dirname "$0")/.."

# Until tests/CMakeLists.txt adds tests/fuzz itself, a project include does
# (it brings the fuzz.replay.* regression tests).
hook=()
grep -q 'add_subdirectory(fuzz)' tests/CMakeLists.txt ||
  hook=("-DCMAKE_PROJECT_INCLUDE=$PWD/tests/fuzz/fuzz_hook.cmake")

cmake --preset asan -DPOND_BUILD_TESTS=ON "${hook[@]}" >/dev/null
cmake --build --preset asan -j "${POND_JOBS:-$(nproc)}"
ctest --preset asan -j "${POND_CTEST_JOBS:-2}" -E '^deploy' "$@"
