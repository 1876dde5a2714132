add_executable(core_tests scene_test.cpp heightfield_test.cpp invariants_test.cpp
               hard_cases_test.cpp io_test.cpp plan_test.cpp)
target_link_libraries(core_tests PRIVATE pond_core pond_io pond_test_main)
catch_discover_tests(core_tests TEST_PREFIX "core: " PROPERTIES TIMEOUT 600)
