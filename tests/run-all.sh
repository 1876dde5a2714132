#!/usr/bin/env bash
# run-all.sh: every test of the project, from a fresh Debian 12 machine.
# Installs what it needs (deploy/install-deps.sh), builds the release preset,
# runs CTest (core, GL on llvmpipe, server, browser), then the container test.
# This is the README's test command and what .ci/run runs.
set -euo pipefail
cd "$(dirname "$0")/.."

bash deploy/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
ctest --preset release -j 2

if [[ -f deploy/test-container.sh && "${POND_SKIP_CONTAINER:-0}" != 1 ]]; then
  bash deploy/test-container.sh
fi
