# Pond: interactive caustics render service (Trendall & Stewart, EGWR 2000).
# Parts: render/core (pure C++ model and CPU methods), render/io (PNG, .npy,
# tone map), render/gl (EGL + OpenGL passes), server/ (Beast HTTP+WebSocket),
# cli/ (the `pond` command), tests/ (Catch2 under CTest).
cmake_minimum_required(VERSION 3.25)
project(pond VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(POND_BUILD_TESTS "Build the test suite" ON)
option(POND_BUILD_GL "Build the EGL/OpenGL backend" ON)
option(POND_BUILD_SERVER "Build the render server" ON)

add_compile_options(-Wall -Wextra -Wpedantic)

find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)

add_subdirectory(render)
if(POND_BUILD_SERVER)
  add_subdirectory(server)  # before cli/: `pond serve` links it when the target exists
endif()
add_subdirectory(cli)

if(POND_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
