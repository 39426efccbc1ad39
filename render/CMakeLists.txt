# The headless renderer: an OpenGL 3.3 core context from EGL (Mesa's surfaceless platform) or
# OSMesa (opened at run time, not linked), Dear ImGui for the overlay, libpng and the ffmpeg
# command line for output. It draws engine Snapshots only. No GL library is linked: every gl*
# call goes through the pointers of gl_api.hpp, loaded from the context in use.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(PNG REQUIRED)

# The GL function pointers, for the renderer and the ImGui backend.
add_library(efgsim_gl_api STATIC gl_api.cpp)
target_include_directories(efgsim_gl_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(efgsim_gl_api PRIVATE efgsim_warnings)
# Debian's libimgui.a carries an OpenGL 3 backend whose loader looks for libGL; the backend is
# compiled here against gl_api.hpp's pointers instead (a custom loader).
set(IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends)
add_library(efgsim_imgui_gl3 STATIC ${IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
target_include_directories(efgsim_imgui_gl3 PUBLIC /usr/include/imgui/backends)
target_compile_definitions(efgsim_imgui_gl3 PRIVATE IMGUI_IMPL_OPENGL_LOADER_CUSTOM)
target_compile_options(efgsim_imgui_gl3 PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/gl_api.hpp)
target_link_libraries(efgsim_imgui_gl3 PUBLIC PkgConfig::IMGUI efgsim_gl_api)

find_package(Threads REQUIRED)
add_library(efgsim_render STATIC
  async_writer.cpp
  egl_context.cpp
  gl_context.cpp
  image_output.cpp
  movie_format.cpp
  yuv420.cpp
  offscreen_gl.cpp
  osmesa_context.cpp
  overlay.cpp
  painter.cpp
  png_read.cpp
  scene_drawer.cpp
  stroke_text.cpp
  view.cpp
  world_scale.cpp
)
target_link_libraries(efgsim_render PUBLIC efgsim_engine efgsim_imgui_gl3 PNG::PNG Threads::Threads
                                    efgsim_io PRIVATE PkgConfig::EGL ${CMAKE_DL_LIBS} fmt::fmt
                                    efgsim_warnings)
# Float pixel geometry from integer sizes and counts throughout: narrowing is intended.
target_compile_options(efgsim_render PRIVATE -Wno-conversion)
