add_executable(efgsim efgsim.cpp output_files.cpp static_report.cpp)
target_link_libraries(efgsim PRIVATE efgsim_scene CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                                     efgsim_warnings)

add_executable(cantilever_study cantilever_study.cpp)
target_link_libraries(cantilever_study PRIVATE efgsim_scene CLI11::CLI11 fmt::fmt efgsim_warnings)
