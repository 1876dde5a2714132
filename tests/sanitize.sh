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
#   the tests whose pass condition is a speed: a frame rate, a latency or a
#   deadline measured on the release build (server.soak: fast viewers keep
#   90% of their rate; slow_viewer_does_not_slow_others: 90% of 30 fps;
#   two_viewers_see_the_same_frames: 10 frames in common in a fixed time;
#   sigterm_while_streaming: a 320^2 exact render answered within the 5 s
#   grace period; browser: frames within 15 s; server.fair.a_calm_pond_*:
#   a calm viewer's fps beside heavy work, 75% of its own; server.fair.
#   absurd_work_*: a refusal within 2 s, 2.42 s sanitized beside another
#   test; sigterm_stops_a_heavy_live_pond: exit within grace + 1 s, 3.03 s
#   sanitized: both passed sanitized alone, 2026-12-16). A Debug ASan build runs
#   5-20x slower, so they fail on speed alone (2026-12-16: no sanitizer
#   report in any of them, docs/reliability.md). Every other server test,
#   the fault tests and the fuzz replays run sanitized.
set -euo pipefail
cd "$(dirname "$0")/.."

# Until tests/CMakeLists.txt adds tests/fuzz itself, a project include does
# (it brings the fuzz.replay.* regression tests).
hook=()
grep -q 'add_subdirectory(fuzz)' tests/CMakeLists.txt ||
  hook=("-DCMAKE_PROJECT_INCLUDE=$PWD/tests/fuzz/fuzz_hook.cmake")

cmake --preset asan -DPOND_BUILD_TESTS=ON "${hook[@]}" >/dev/null
cmake --build --preset asan -j "${POND_JOBS:-$(nproc)}"
speed='^deploy|^server\.soak$|^server\.py\.(slow_viewer_does_not_slow_others|two_viewers_see_the_same_frames)$'
speed+='|^server\.fault\.sigterm_while_streaming$|^browser$|^server\.fair\.(a_calm_pond_keeps_its_frames|absurd_work_is_refused_at_once|sigterm_stops_a_heavy_live_pond)$'
ctest --preset asan -j "${POND_CTEST_JOBS:-2}" -E "$speed" "$@"
