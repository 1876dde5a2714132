# cli/: the `pond` command (render, plan, bench, bench accuracy, bench --live, devices, serve).
add_executable(pond main.cpp render_cmd.cpp bench_util.cpp bench_cmd.cpp bench_accuracy.cpp bench_live.cpp)
target_link_libraries(pond PRIVATE pond_render)
if(TARGET pond_server)
  target_link_libraries(pond PRIVATE pond_server)
  target_compile_definitions(pond PRIVATE POND_HAVE_SERVER=1)
endif()
target_compile_definitions(pond PRIVATE POND_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
