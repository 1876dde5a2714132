# server/: the render server (`pond serve`): Beast HTTP + WebSocket.
#   pond_server   the library cli/ links; entry point in server.h
#   pond-server   the same entry point as a program of its own (tests, bench)
# Beast translation units are heavy: keep their number small.
find_package(Boost 1.74 REQUIRED)

add_library(pond_server STATIC
  config.cpp protocol.cpp metrics.cpp pond.cpp pond_refine.cpp pond_schedule.cpp pond_registry.cpp render_cost.cpp frame_encoder.cpp renderer.cpp
  listener.cpp http_session.cpp websocket_session.cpp server.cpp
  handlers/router.cpp handlers/access.cpp handlers/responses.cpp handlers/render_args.cpp
  handlers/render_api.cpp handlers/ponds_api.cpp handlers/static_files.cpp)
target_include_directories(pond_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pond_server PUBLIC pond_render Boost::headers Threads::Threads)
target_compile_definitions(pond_server PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)

add_executable(pond-server main.cpp)
target_link_libraries(pond-server PRIVATE pond_server)

# PNG settings and a live frame's bytes and encode time (docs/frames.md).
add_executable(frame_bench bench/frame_bench.cpp)
target_link_libraries(frame_bench PRIVATE pond_render)
