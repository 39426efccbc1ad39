# The HTTP layer of `efgsim view` (docs/view.md): a request parser, a small HTTP/1.1 server on
# POSIX sockets and the latest-frame channel with its MJPEG stream. The standard library only;
# it knows nothing of the simulation. Linked by the view command, the tests and the fuzzer.
find_package(Threads REQUIRED)
add_library(efgsim_http STATIC http_request.cpp http_server.cpp frame_channel.cpp)
target_include_directories(efgsim_http PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(efgsim_http PUBLIC Threads::Threads PRIVATE efgsim_warnings)

# The view itself: the session loop with its control panel, the input of the browser, JPEG
# frames (libturbojpeg), the routes of the API and the page (tools/view/page/, compiled in).
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp
          -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/page -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
  DEPENDS page/index.html page/view.js page/view.css embed_page.cmake
  COMMENT "Embedding the page of efgsim view")
add_library(efgsim_view STATIC view_loop.cpp control_panel.cpp imgui_input.cpp jpeg_encoder.cpp
                               driver_lease.cpp view_routes.cpp view_command.cpp
                               ${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp)
target_link_libraries(efgsim_view PUBLIC efgsim_http efgsim_inspect_shell PkgConfig::TURBOJPEG
                                  nlohmann_json::nlohmann_json fmt::fmt PRIVATE efgsim_warnings)
