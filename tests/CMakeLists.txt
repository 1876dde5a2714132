# tests/: Catch2 2.13 (Debian's catch2) under CTest, one folder per part.
find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(pond_test_main STATIC test_main.cpp)
target_link_libraries(pond_test_main PUBLIC Catch2::Catch2)

add_subdirectory(core)
foreach(part gl server deploy browser)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
# Fuzz targets' regression replay (fuzz.replay.<target>); the libFuzzer
# binaries themselves only with POND_FUZZ=ON and clang (tests/fuzz/run.sh).
add_subdirectory(fuzz)
