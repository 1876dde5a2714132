# targets.cmake: the targets of tests/fuzz (see CMakeLists.txt there), in a
# file of its own so that fuzz_hook.cmake can include it too.
option(POND_FUZZ "Build the libFuzzer targets (clang only)" OFF)
get_property(pond_fuzz_added GLOBAL PROPERTY POND_FUZZ_ADDED)
if(pond_fuzz_added)
  return()
endif()
set_property(GLOBAL PROPERTY POND_FUZZ_ADDED ON)
set(fuzz_dir ${CMAKE_CURRENT_LIST_DIR})

set(POND_FUZZ_TARGETS ws_message scene npy png16_roundtrip npy_roundtrip http_request)

find_package(Boost 1.74 REQUIRED)

# protocol.cpp and the REST render's argument parser on their own: the rest
# of pond_server (the Beast sessions) is neither needed nor cheap to compile
# with coverage instrumentation.
add_library(pond_fuzz_protocol STATIC ${PROJECT_SOURCE_DIR}/server/protocol.cpp
                                      ${PROJECT_SOURCE_DIR}/server/handlers/render_args.cpp)
target_include_directories(pond_fuzz_protocol PUBLIC ${PROJECT_SOURCE_DIR}/server)
target_link_libraries(pond_fuzz_protocol PUBLIC pond_render)

set(pond_fuzz_libs_ws_message pond_fuzz_protocol)
set(pond_fuzz_libs_scene pond_core)
set(pond_fuzz_libs_npy pond_io)
set(pond_fuzz_libs_png16_roundtrip pond_io)
set(pond_fuzz_libs_npy_roundtrip pond_io)
set(pond_fuzz_libs_http_request pond_fuzz_protocol Boost::headers)

set(fuzzing OFF)
if(POND_FUZZ)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(fuzzing ON)
    if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
      message(WARNING "POND_FUZZ: the libraries are not built with -fsanitize=fuzzer-no-link; "
                      "libFuzzer sees coverage of the targets only (use tests/fuzz/run.sh)")
    endif()
  else()
    message(WARNING "POND_FUZZ=ON needs clang (CXX=clang++-14); building the replay programs only")
  endif()
endif()

foreach(t ${POND_FUZZ_TARGETS})
  if(fuzzing)
    add_executable(fuzz_${t} ${fuzz_dir}/${t}.cpp)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    set(exe fuzz_${t})
  else()
    add_executable(fuzz_replay_${t} ${fuzz_dir}/${t}.cpp ${fuzz_dir}/replay_main.cpp)
    set(exe fuzz_replay_${t})
    add_test(NAME fuzz.replay.${t}
             COMMAND fuzz_replay_${t} ${fuzz_dir}/regressions/${t}
                     ${fuzz_dir}/corpus/${t})
    set_tests_properties(fuzz.replay.${t} PROPERTIES TIMEOUT 300 LABELS fuzz)
  endif()
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/fuzz)
  target_link_libraries(${exe} PRIVATE ${pond_fuzz_libs_${t}})
  target_compile_definitions(${exe} PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
endforeach()
