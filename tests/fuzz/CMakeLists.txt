# tests/fuzz/: fuzz targets and their regression replay (docs/reliability.md).
# Each target is one .cpp exposing LLVMFuzzerTestOneInput:
#   POND_FUZZ=ON with clang: fuzz_<target>, linked with libFuzzer
#     (-fsanitize=fuzzer,address,undefined). tests/fuzz/run.sh configures
#     build/fuzz with the whole project compiled -fsanitize=fuzzer-no-link,
#     address,undefined and runs them for a bounded time.
#   otherwise (any compiler, GCC included): fuzz_replay_<target>, the same
#     code with replay_main.cpp; CTest `fuzz.replay.<target>` feeds it every
#     file of regressions/<target>/ and corpus/<target>/.
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
