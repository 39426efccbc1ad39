# The inspect session (no GL, no terminal): also linked by the tests.
add_library(efgsim_inspect STATIC interrupt.cpp output_files.cpp overlay_data.cpp inspect/checkpoint.cpp
                                  inspect/session.cpp inspect/state_report.cpp)
target_link_libraries(efgsim_inspect PUBLIC efgsim_scene efgsim_render efgsim_io fmt::fmt
                                     nlohmann_json::nlohmann_json PRIVATE efgsim_warnings)

# A study's cases and plan (no processes, no charts): also linked by the tests.
add_library(efgsim_study STATIC history_writer.cpp study/case_run.cpp study/chart_names.cpp study/closed_form.cpp
            study/metric.cpp study/study_plan.cpp)
target_link_libraries(efgsim_study PUBLIC efgsim_inspect PRIVATE efgsim_warnings)

add_executable(efgsim efgsim.cpp dynamic_run.cpp
                      progress_bar.cpp render_command.cpp compare_command.cpp
                      static_report.cpp step_report.cpp model_report.cpp inspect/inspect_command.cpp inspect/snap.cpp
                      study/spawn_logged.cpp study/study_command.cpp study/study_report.cpp
                      study/study_table.cpp study/study_orders.cpp study/study_charts.cpp)
target_link_libraries(efgsim PRIVATE efgsim_study efgsim_inspect efgsim_scene efgsim_render CLI11::CLI11 fmt::fmt
                                     nlohmann_json::nlohmann_json efgsim_warnings)

add_executable(cantilever_study cantilever_study.cpp)
target_link_libraries(cantilever_study PRIVATE efgsim_scene CLI11::CLI11 fmt::fmt efgsim_warnings)

# Benchmarks (Google Benchmark, installed by tools/install-deps.sh; not part of the tests).
find_package(benchmark REQUIRED)
add_executable(efgsim_bench bench_step.cpp)
target_link_libraries(efgsim_bench PRIVATE efgsim_scene benchmark::benchmark efgsim_warnings)
target_compile_definitions(efgsim_bench PRIVATE EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(history_compare history_compare.cpp)
target_link_libraries(history_compare PRIVATE CLI11::CLI11 fmt::fmt efgsim_warnings)

add_executable(efgsim_bench_render bench_render.cpp)
target_link_libraries(efgsim_bench_render PRIVATE efgsim_inspect efgsim_scene efgsim_render fmt::fmt efgsim_warnings)
target_compile_definitions(efgsim_bench_render PRIVATE EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
