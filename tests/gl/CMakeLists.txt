# tests/gl: the GL backend against its CPU twin, on whatever context EGL gives
# (llvmpipe on a machine without a GPU). Needs render/gl (POND_BUILD_GL).
if(TARGET pond_gl)
  add_executable(gl_tests gl_methods_test.cpp gl_backend_test.cpp gl_view_test.cpp)
  target_include_directories(gl_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/core)
  target_link_libraries(gl_tests PRIVATE pond_gl pond_core pond_io pond_test_main)
  catch_discover_tests(gl_tests TEST_PREFIX "gl: " PROPERTIES TIMEOUT 900)
endif()
if(TARGET pond_gl)
  add_executable(gl_bench gl_bench.cpp)
  target_link_libraries(gl_bench PRIVATE pond_gl pond_core pond_io)
endif()
if(TARGET pond_gl)
  add_executable(scene_view_bench scene_view_bench.cpp)
  target_link_libraries(scene_view_bench PRIVATE pond_gl pond_core pond_io)
endif()
if(TARGET pond_gl AND TARGET pond)
  add_test(NAME "gl: pond bench reports every backend, method and grid with the GL/CPU ratio"
           COMMAND ${CMAKE_COMMAND} -DPOND=$<TARGET_FILE:pond> -DCSV=${CMAKE_CURRENT_BINARY_DIR}/bench_cmd_test.csv
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_cmd_test.cmake)
  set_tests_properties("gl: pond bench reports every backend, method and grid with the GL/CPU ratio" PROPERTIES TIMEOUT 300)
endif()
