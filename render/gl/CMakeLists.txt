# render/gl: the EGL + OpenGL 4.3 compute backend (gl_backend.h). Each pass is
# one C++ unit beside its GLSL (passes/<name>.{cpp,glsl}); the GLSL is embedded
# into the library at build time by embed_shaders.cmake.
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)

set(pond_gl_passes heightfield surface splat_deposit splat_blur exact paper paper8 tonemap scene_view)

set(pond_gl_glsl)
set(pond_gl_pass_sources)
foreach(p IN LISTS pond_gl_passes)
  list(APPEND pond_gl_glsl ${CMAKE_CURRENT_SOURCE_DIR}/passes/${p}.glsl)
  list(APPEND pond_gl_pass_sources passes/${p}.cpp)
endforeach()
list(APPEND pond_gl_glsl ${CMAKE_CURRENT_SOURCE_DIR}/passes/common.glsl)

set(pond_gl_embedded ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${pond_gl_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${pond_gl_embedded} "-DIN=${pond_gl_glsl}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${pond_gl_glsl} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GL shaders"
  VERBATIM)

add_library(pond_gl STATIC
  gl_backend.cpp context.cpp gl_util.cpp
  ${pond_gl_pass_sources} ${pond_gl_embedded})
target_include_directories(pond_gl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pond_gl PUBLIC pond_core pond_io PRIVATE OpenGL::EGL OpenGL::OpenGL)
