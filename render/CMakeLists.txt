# The headless renderer: OSMesa (Mesa's llvmpipe, no X server or GPU), Dear ImGui for the
# overlay, libpng and the ffmpeg command line for output. It draws engine Snapshots only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_package(PNG REQUIRED)

# Debian's libimgui.a carries an OpenGL 3 backend whose loader looks for libGL; under OSMesa
# the backend must be compiled here with the GL prototypes that libOSMesa exports.
set(IMGUI_BACKENDS /usr/share/doc/libimgui-dev/examples/backends)
add_library(efgsim_imgui_gl3 STATIC ${IMGUI_BACKENDS}/imgui_impl_opengl3.cpp)
target_include_directories(efgsim_imgui_gl3 PUBLIC /usr/include/imgui/backends)
target_compile_definitions(efgsim_imgui_gl3 PRIVATE IMGUI_IMPL_OPENGL_LOADER_CUSTOM GL_GLEXT_PROTOTYPES)
target_compile_options(efgsim_imgui_gl3 PRIVATE -include GL/gl.h)
target_link_libraries(efgsim_imgui_gl3 PUBLIC PkgConfig::IMGUI PkgConfig::OSMESA)

find_package(Threads REQUIRED)
add_library(efgsim_render STATIC
  async_writer.cpp
  image_output.cpp
  movie_format.cpp
  offscreen_gl.cpp
  overlay.cpp
  painter.cpp
  png_read.cpp
  scene_drawer.cpp
  view.cpp
)
target_link_libraries(efgsim_render PUBLIC efgsim_engine efgsim_imgui_gl3 PkgConfig::OSMESA
                                    PNG::PNG Threads::Threads efgsim_io PRIVATE efgsim_warnings)
# Float pixel geometry from integer sizes and counts throughout: narrowing is intended.
target_compile_options(efgsim_render PRIVATE -Wno-conversion)
