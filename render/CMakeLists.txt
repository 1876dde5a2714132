# render/: the model and its backends.
#   pond_core  pure C++: scene, heightfield, optics, the CPU methods, the plan,
#              the backend interface and its frame driver, the tone map, the scene view
#   pond_io    encoders over fields and RGB8 images: PNG / .npy / resize (libpng)
#   pond_gl    EGL + OpenGL backend (render/gl)
#   pond_render  the one place that picks a backend (select.h), a frame's view to bytes (output.h)
add_library(pond_core STATIC
  core/scene.cpp core/heightfield.cpp core/heightfield_simd.cpp core/optics.cpp core/lobe.cpp
  core/pattern.cpp core/plan.cpp core/parallel.cpp
  core/reference.cpp core/exact.cpp core/splat.cpp core/paper.cpp core/paper8.cpp
  core/backend.cpp core/frame_driver.cpp core/cpu_backend.cpp core/tonemap.cpp core/view.cpp)
target_include_directories(pond_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pond_core PUBLIC nlohmann_json::nlohmann_json Threads::Threads)
# The per-pair loops of the methods are written branch-free for the vectoriser,
# which GCC runs in full only at -O3. No math errno: nothing reads it.
target_compile_options(pond_core PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3> -fno-math-errno)

add_library(pond_io STATIC io/png.cpp io/npy.cpp io/encode.cpp io/resize.cpp)
target_include_directories(pond_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pond_io PUBLIC pond_core PNG::PNG)

add_library(pond_render STATIC select.cpp output.cpp)
target_include_directories(pond_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pond_render PUBLIC pond_core pond_io)

if(POND_BUILD_GL AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gl/CMakeLists.txt)
  add_subdirectory(gl)
  target_link_libraries(pond_render PUBLIC pond_gl)
  target_compile_definitions(pond_render PRIVATE POND_HAVE_GL=1)
endif()
# Vector types as values inside the target_clones kernel: GCC warns that their
# ABI differs between clones; they never cross a call (all inlined).
set_source_files_properties(core/heightfield_simd.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
