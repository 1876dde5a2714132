#!/usr/bin/env bash
# run.sh: builds the libFuzzer targets in build/fuzz (clang-14, the whole
# project compiled with -fsanitize=fuzzer-no-link,address,undefined; no GL,
# no server sessions; only the fuzz targets are built) and runs each target
# for a bounded time. New inputs go to build/fuzz/corpus/<target>/ (the seeds
# in tests/fuzz/corpus/ are real examples plus the inputs of the long run
# that reach new edges: docs/reliability.md); every crashing, leaking, timing-out or
# OOM input is copied to tests/fuzz/regressions/<target>/, which the normal
# build replays under CTest (fuzz.replay.<target>).
#
#   tests/fuzz/run.sh                       # every target, 30 s each
#   POND_FUZZ_SECONDS=300 tests/fuzz/run.sh scene npy
#   POND_FUZZ_RUNS=10000000 POND_FUZZ_SECONDS=3600 tests/fuzz/run.sh npy
#                          # the long run: stop at 1e7 executions (or the time)
#   POND_FUZZ_SUMMARY=build/fuzz/summary-a.txt ...   # two runs side by side
#
# Exit status: 0 when no target crashed, 1 otherwise. A summary table is
# printed and kept in build/fuzz/summary.txt.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
seconds=${POND_FUZZ_SECONDS:-30}
all=(ws_message scene npy png16_roundtrip npy_roundtrip http_request)
targets=("$@")
[[ ${#targets[@]} -eq 0 ]] && targets=("${all[@]}")
build=build/fuzz
if ! command -v clang++-14 >/dev/null || ! compgen -G '/usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a' >/dev/null; then
  echo "run.sh: needs clang++-14 and libFuzzer (apt-get install clang-14 libclang-rt-14-dev)" >&2
  exit 2
fi

# Until tests/CMakeLists.txt adds the folder itself, a project include does.
hook=()
grep -q 'add_subdirectory(fuzz)' tests/CMakeLists.txt ||
  hook=("-DCMAKE_PROJECT_INCLUDE=$root/tests/fuzz/fuzz_hook.cmake")
flags="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DPOND_FUZZ=ON -DPOND_BUILD_TESTS=ON -DPOND_BUILD_GL=OFF -DPOND_BUILD_SERVER=OFF \
  "-DCMAKE_CXX_FLAGS=$flags" "${hook[@]}" >/dev/null
cmake --build "$build" -j "${POND_FUZZ_JOBS:-2}" --target "${targets[@]/#/fuzz_}"

summary=${POND_FUZZ_SUMMARY:-$build/summary.txt}
runs=()
[[ -n ${POND_FUZZ_RUNS:-} ]] && runs=("-runs=$POND_FUZZ_RUNS")
printf '%-16s %6s %10s %8s %6s %6s %12s %7s\n' target seconds execs exec/s cov ft corpus crashes | tee "$summary"
failed=0
for t in "${targets[@]}"; do
  exe=$build/tests/fuzz/fuzz_$t
  work=$build/corpus/$t
  art=$build/artifacts/$t
  log=$build/logs/$t.log
  mkdir -p "$work" "$art" "$(dirname "$log")" "tests/fuzz/regressions/$t"
  dict=()
  [[ -f tests/fuzz/$t.dict ]] && dict=("-dict=tests/fuzz/$t.dict")
  # Known crashes first: a regression that still crashes is reported as such.
  if ! "$exe" -runs=0 "tests/fuzz/regressions/$t" >"$log.replay" 2>&1; then
    echo "$t: a saved regression still fails (see $log.replay)"
  fi
  start=$(date +%s)
  rc=0
  "$exe" -max_total_time="$seconds" "${runs[@]}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$art/" "${dict[@]}" "$work" "tests/fuzz/corpus/$t" >"$log" 2>&1 || rc=$?
  elapsed=$(( $(date +%s) - start ))
  crashes=0
  for f in "$art"/crash-* "$art"/leak-* "$art"/timeout-* "$art"/oom-* "$art"/slow-unit-*; do
    [[ -f $f ]] || continue
    cp -n "$f" "tests/fuzz/regressions/$t/" && crashes=$((crashes + 1))
    rm -f "$f"
  done
  [[ $rc -ne 0 || $crashes -ne 0 ]] && failed=1
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  eps=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | grep -E 'cov: ' | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.* corp: \([0-9]*\/[0-9]*[a-zA-Z]*\).*/\1/p' <<<"$last")
  printf '%-16s %6s %10s %8s %6s %6s %12s %7s\n' "$t" "$elapsed" "${execs:-?}" "${eps:-?}" \
    "${cov:-?}" "${ft:-?}" "${corp:-?}" "$crashes" | tee -a "$summary"
  if [[ $rc -ne 0 ]]; then
    echo "  $t exited $rc; the report:"
    grep -E 'ERROR|SUMMARY|invariant broken|terminate|Test unit written' "$log" | head -8 | sed 's/^/    /'
  fi
done
exit "$failed"
