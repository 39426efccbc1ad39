# tools/: the efgsim command and what it is built from, by kind.
#   common/   exit statuses, the input-error type, interrupts, outputs, the overlay's data,
#             history.csv, the progress bar: shared by every command (efgsim_tool_common)
#   scene/    the scene loader (efgsim_scene, its own CMakeLists; linked by tests and fuzz)
#   inspect/  the inspect session (efgsim_inspect)   study/  a study's cases and plan (efgsim_study)
#   efgsim/   the command: main.cpp parses the command line and dispatches to one file per command
#   bench/    benchmarks   paper/  the paper's tables (history_compare)
#   scripts/  install-deps.sh, sanitize-and-fuzz.sh, fuzz.sh   sanitizers/  ASan/LSan settings

# What every command shares (no GL context, no terminal): also linked by the tests.
add_library(efgsim_tool_common STATIC common/interrupt.cpp common/output_files.cpp
                                      common/overlay_data.cpp common/history_writer.cpp
                                      common/progress_bar.cpp common/frame_capture.cpp
                                      common/paraview_output.cpp)
target_link_libraries(efgsim_tool_common PUBLIC efgsim_scene efgsim_render efgsim_io fmt::fmt
                                         nlohmann_json::nlohmann_json PRIVATE efgsim_warnings)

# The inspect session (no GL, no terminal): also linked by the tests.
add_library(efgsim_inspect STATIC inspect/checkpoint.cpp inspect/session.cpp inspect/state_report.cpp)
target_link_libraries(efgsim_inspect PUBLIC efgsim_tool_common PRIVATE efgsim_warnings)

# The inspect command language and its snapshots (GL): the inspect and view commands.
add_library(efgsim_inspect_shell STATIC inspect/shell.cpp inspect/snap.cpp)
target_link_libraries(efgsim_inspect_shell PUBLIC efgsim_inspect efgsim_render PRIVATE efgsim_warnings)

# A study's cases and plan (no processes, no charts): also linked by the tests.
add_library(efgsim_study STATIC study/case_run.cpp study/chart_names.cpp study/closed_form.cpp
            study/metric.cpp study/study_plan.cpp)
target_link_libraries(efgsim_study PUBLIC efgsim_tool_common PRIVATE efgsim_warnings)

# The command: main.cpp dispatches; one file per command.
add_executable(efgsim efgsim/main.cpp efgsim/run_command.cpp efgsim/check_command.cpp
                      efgsim/dynamic_run.cpp efgsim/static_report.cpp efgsim/step_report.cpp
                      efgsim/model_report.cpp efgsim/render_command.cpp efgsim/compare_command.cpp
                      inspect/inspect_command.cpp
                      study/spawn_logged.cpp study/study_command.cpp study/study_report.cpp
                      study/study_table.cpp study/study_orders.cpp study/study_charts.cpp
                      study/study_pivot.cpp)
efgsim_precompile(efgsim <fmt/format.h> <Eigen/Dense> <nlohmann/json.hpp> <filesystem> <string>
                  <vector> <algorithm> <cmath>)
target_link_libraries(efgsim PRIVATE efgsim_study efgsim_view efgsim_inspect efgsim_tool_common efgsim_scene
                                     efgsim_render CLI11::CLI11 fmt::fmt
                                     nlohmann_json::nlohmann_json efgsim_warnings)

# The paper's tables (tools/paper/README.md says how it overlaps efgsim study / compare).
add_executable(history_compare paper/history_compare.cpp)
target_link_libraries(history_compare PRIVATE CLI11::CLI11 fmt::fmt efgsim_warnings)
target_include_directories(history_compare PRIVATE ${PROJECT_SOURCE_DIR})  # tools/common/exit_status.hpp

# Benchmarks (Google Benchmark, installed by tools/scripts/install-deps.sh; not part of the tests).
find_package(benchmark REQUIRED)
add_executable(efgsim_bench bench/bench_step.cpp)
target_link_libraries(efgsim_bench PRIVATE efgsim_scene benchmark::benchmark efgsim_warnings)
target_compile_definitions(efgsim_bench PRIVATE EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Issue 16's accuracy-vs-speed and dissipation tables (docs/results/accuracy-vs-speed.md).
add_executable(efgsim_accuracy bench/accuracy_vs_speed.cpp)
target_link_libraries(efgsim_accuracy PRIVATE efgsim_scene efgsim_warnings)
target_compile_definitions(efgsim_accuracy PRIVATE EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# At -O1 as the tests: what it times is the engine's (-O3); its own code (the eigen solvers of
# its references) took 32 s to compile at -O3, the longest file of the build.
target_compile_options(efgsim_accuracy PRIVATE -O1)
# Issue 15's targets for efgsim view (frames/s, click-to-frame latency, watchers).
add_executable(efgsim_bench_view bench/bench_view.cpp)
target_link_libraries(efgsim_bench_view PRIVATE efgsim_view efgsim_warnings)
target_compile_definitions(efgsim_bench_view PRIVATE EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(efgsim_bench_render bench/bench_render.cpp)
target_link_libraries(efgsim_bench_render PRIVATE efgsim_tool_common efgsim_scene efgsim_render
                                                  fmt::fmt efgsim_warnings)
target_compile_definitions(efgsim_bench_render PRIVATE EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_subdirectory(view)
