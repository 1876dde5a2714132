#!/usr/bin/env bash
# run-all.sh: every test of the project, from a fresh Debian 12 machine.
# This is the README's test command and what .ci/run runs. In order:
#   1. deploy/install-deps.sh (every package building and testing need)
#   2. the release preset: build, then CTest (core, GL on llvmpipe, server,
#      soak, browser, deploy manifests, fuzz regression replay)
#   3. tests/fuzz/run.sh: each libFuzzer target for POND_FUZZ_SECONDS (30 s)
#   4. tests/sanitize.sh: the whole suite again under ASan + UBSan
#   5. deploy/test-container.sh: the real image under podman
# Each stage after 2 can be skipped for a quick local run:
#   POND_SKIP_FUZZ=1 POND_SKIP_SANITIZE=1 POND_SKIP_CONTAINER=1 tests/run-all.sh
set -euo pipefail
cd "$(dirname "$0")/.."

started=$(date +%s)
stage() { printf '\n== run-all: %s (%d s in)\n' "$1" "$(( $(date +%s) - started ))"; }

stage "packages"
bash deploy/install-deps.sh

stage "release build and tests"
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
ctest --preset release -j 2

if [[ "${POND_SKIP_FUZZ:-0}" != 1 ]]; then
  stage "fuzzing, ${POND_FUZZ_SECONDS:-30} s a target"
  bash tests/fuzz/run.sh
fi

if [[ "${POND_SKIP_SANITIZE:-0}" != 1 ]]; then
  stage "the suite under ASan + UBSan"
  bash tests/sanitize.sh
fi

if [[ "${POND_SKIP_CONTAINER:-0}" != 1 ]]; then
  stage "container"
  bash deploy/test-container.sh
fi

stage "done"
