# The scene loader: TOML (toml++) to the engine's ModelSpec and Model. A target of its own so
# that the engine stays free of file formats; the tools and the tests link it.
add_library(efgsim_scene STATIC
  scene_loader.cpp
  set_override.cpp
  toml_guard.cpp
  toml_reader.cpp
)
target_link_libraries(efgsim_scene PUBLIC efgsim_engine tomlplusplus::tomlplusplus
                                   PRIVATE efgsim_warnings)
