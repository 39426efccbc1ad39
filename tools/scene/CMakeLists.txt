# The scene loader: TOML (toml++) to the engine's ModelSpec and Model. A target of its own so
# that the engine stays free of file formats; the tools and the tests link it.
add_library(efgsim_scene STATIC
  run_setup.cpp
  scene_loader.cpp
  set_override.cpp
  toml_guard.cpp
  toml_reader.cpp
)
target_link_libraries(efgsim_scene PUBLIC efgsim_engine PRIVATE efgsim_warnings)
if(EFGSIM_SANITIZE)
  # The sanitizer build compiles toml++ from its header instead of linking Debian's
  # libtomlplusplus.so, so that the parser that reads untrusted bytes is instrumented too
  # (ASan, UBSan and the fuzzer's coverage).
  get_target_property(EFGSIM_TOML_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(efgsim_scene SYSTEM PUBLIC ${EFGSIM_TOML_INCLUDE})
  target_compile_definitions(efgsim_scene PUBLIC TOML_HEADER_ONLY=1)
  target_compile_options(efgsim_scene PUBLIC
    -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_sanitizer_config.hpp)
else()
  target_link_libraries(efgsim_scene PUBLIC tomlplusplus::tomlplusplus)
endif()
