add_executable(core_tests scene_test.cpp heightfield_test.cpp invariants_test.cpp
               hard_cases_test.cpp io_test.cpp plan_test.cpp schema_test.cpp view_test.cpp)
target_link_libraries(core_tests PRIVATE pond_core pond_io pond_test_main)
target_compile_definitions(core_tests PRIVATE POND_PROTO_DIR="${PROJECT_SOURCE_DIR}/proto")
catch_discover_tests(core_tests TEST_PREFIX "core: " PROPERTIES TIMEOUT 600)

add_test(NAME "core: scene schema and examples agree (jsonschema)"
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/schema_check.py ${PROJECT_SOURCE_DIR}/proto)

# The CLI's contract: exit 2 and the validator's message on bad input, no partial file.
add_test(NAME "core: pond CLI end to end"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:pond> ${PROJECT_SOURCE_DIR}/proto)

# `pond bench --live` at a small grid: the table, the CSV, the drag's phases.
add_test(NAME "core: pond bench --live reports pebbles and a drag, every figure positive"
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_live_test.sh $<TARGET_FILE:pond>)
