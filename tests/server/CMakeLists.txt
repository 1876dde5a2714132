# tests/server/: the render server against its real binary on an ephemeral
# port, from a Beast client (server_test.cpp) and from an independent Python
# `websockets` client (test_ws.py; Debian's /usr/bin/python3).
if(NOT TARGET pond-server)
  return()
endif()

find_package(Boost 1.74 REQUIRED)
add_executable(server_test server_test.cpp)
target_link_libraries(server_test PRIVATE pond_test_main pond_io Boost::headers Threads::Threads)
target_compile_definitions(server_test PRIVATE POND_SERVER_BIN="$<TARGET_FILE:pond-server>"
                                               POND_FUZZ_REGRESSIONS="${PROJECT_SOURCE_DIR}/tests/fuzz/regressions")
if(TARGET pond)
  target_compile_definitions(server_test PRIVATE POND_CLI_BIN="$<TARGET_FILE:pond>")
  add_dependencies(server_test pond)
endif()
add_dependencies(server_test pond-server)
add_test(NAME server.beast COMMAND server_test)
set_tests_properties(server.beast PROPERTIES TIMEOUT 180 LABELS server)

# The pond's render scheduling in process (pond::step), with the CPU backend.
add_executable(pond_test pond_test.cpp)
target_link_libraries(pond_test PRIVATE pond_test_main pond_server)
add_test(NAME server.pond COMMAND pond_test)
set_tests_properties(server.pond PROPERTIES TIMEOUT 60 LABELS server)

# The HTTP handlers without a socket (server/handlers/handlers.h).
add_executable(handlers_test handlers_test.cpp)
target_link_libraries(handlers_test PRIVATE pond_test_main pond_server)
target_compile_definitions(handlers_test PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)
add_test(NAME server.handlers COMMAND handlers_test)
set_tests_properties(server.handlers PROPERTIES TIMEOUT 120 LABELS server)

find_program(POND_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(POND_SYSTEM_PYTHON)
  set(cli_arg "")
  if(TARGET pond)
    set(cli_arg --cli $<TARGET_FILE:pond>)
  endif()
  foreach(t impulse_frames_change_near_the_impulse auto_backend two_viewers_see_the_same_frames
            bad_inputs_get_errors_and_the_server_keeps_serving slow_viewer_does_not_slow_others
            sigterm_closes_viewers_going_away sigterm_does_not_wait_for_a_viewer_that_stopped_reading
            rest_render_matches_pond_render
            examples_and_schemas_match_the_server ack_flow_control_holds_frames head_answers_headers_only
            a_network_bind_needs_a_token_by_default)
    add_test(NAME server.py.${t}
             COMMAND ${POND_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_ws.py
                     --server $<TARGET_FILE:pond-server> ${cli_arg} ${t})
    set_tests_properties(server.py.${t} PROPERTIES TIMEOUT 120 LABELS server)
  endforeach()
  foreach(t viewer_reset_mid_frame half_open_connections slowloris gl_failure_falls_back_to_cpu
            gl_lost_while_running_falls_back_to_cpu
            sigterm_while_streaming restart_viewers_reconnect)
    add_test(NAME server.fault.${t}
             COMMAND ${POND_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_faults.py
                     --server $<TARGET_FILE:pond-server> ${t})
    set_tests_properties(server.fault.${t} PROPERTIES TIMEOUT 120 LABELS "server;fault")
  endforeach()
  # Fair shares and bounded work (issue 15): refusals, the REST deadline,
  # SIGTERM with heavy renders in flight; and a calm pond's frame rate beside
  # busy ones, compared with its own rate alone in the same run (nothing else
  # may share the cores meanwhile: RUN_SERIAL).
  foreach(t absurd_work_is_refused_at_once rest_deadline_abandons_a_long_render
            sigterm_stops_a_heavy_rest_render sigterm_stops_a_heavy_live_pond a_calm_pond_keeps_its_frames)
    add_test(NAME server.fair.${t}
             COMMAND ${POND_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fair.py
                     --server $<TARGET_FILE:pond-server> --backend auto ${t})
    set_tests_properties(server.fair.${t} PROPERTIES TIMEOUT 120 LABELS "server;fair")
  endforeach()
  set_tests_properties(server.fair.a_calm_pond_keeps_its_frames PROPERTIES RUN_SERIAL TRUE)
  # Refined when still (issue 16): the one exact frame of a still pond.
  foreach(t one_refined_frame_when_still a_click_stops_a_refinement refine_none_sends_no_refined_frame
            sigterm_stops_a_refinement)
    add_test(NAME server.refine.${t}
             COMMAND ${POND_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_refine.py
                     --server $<TARGET_FILE:pond-server> --backend auto ${t})
    set_tests_properties(server.refine.${t} PROPERTIES TIMEOUT 120 LABELS server)
  endforeach()
  # The REST API's answers, byte for byte, against a recording (rest_golden.json).
  set(golden_args "")
  if(CMAKE_CXX_FLAGS MATCHES "sanitize")
    set(golden_args --sanitized)
  endif()
  add_test(NAME server.rest_golden
           COMMAND ${POND_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rest_golden.py
                   --server $<TARGET_FILE:pond-server> ${golden_args})
  set_tests_properties(server.rest_golden PROPERTIES TIMEOUT 120 LABELS server)
  # Soak and load, bounded for CI: a 10 s baseline and a 100 s load phase (RSS
  # compared from 50 s on), about 140 s in all.
  add_test(NAME server.soak
           COMMAND ${POND_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/soak.py
                   --server $<TARGET_FILE:pond-server> --seconds 100 --warmup 50)
  # Its pass mark compares viewers' frame rates with a baseline taken earlier:
  # nothing else may share the cores meanwhile.
  set_tests_properties(server.soak PROPERTIES TIMEOUT 180 LABELS "server;soak" RUN_SERIAL TRUE)
endif()
