# The HTTP layer of `efgsim view` (docs/view.md): a request parser, a small HTTP/1.1 server on
# POSIX sockets and the latest-frame channel with its MJPEG stream. The standard library only;
# it knows nothing of the simulation. Linked by the view command, the tests and the fuzzer.
find_package(Threads REQUIRED)
add_library(efgsim_http STATIC http_request.cpp http_server.cpp frame_channel.cpp)
target_include_directories(efgsim_http PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(efgsim_http PUBLIC Threads::Threads PRIVATE efgsim_warnings)
