# fuzz_hook.cmake: adds the targets of tests/fuzz to a build whose
# tests/CMakeLists.txt does not (yet) say `add_subdirectory(fuzz)`.
# run.sh and tests/sanitize.sh pass -DCMAKE_PROJECT_INCLUDE=<this file>.
# The include is deferred to the end of the top directory, when pond_core,
# pond_io and enable_testing() exist; targets.cmake does nothing if tests/
# already added the folder.
set(POND_FUZZ_HOOK_DIR ${CMAKE_CURRENT_LIST_DIR})
function(pond_fuzz_hook)
  if(POND_BUILD_TESTS)
    include(${POND_FUZZ_HOOK_DIR}/targets.cmake)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL pond_fuzz_hook)
