# Fuzzing the scene loader and the --set parser (docs/reliability.md).
# efgsim_fuzz_replay runs the fuzz target over the seed corpus and the regression cases in
# every build (a ctest); with EFGSIM_FUZZ (clang) efgsim_scene_fuzzer is the libFuzzer binary.
add_executable(efgsim_fuzz_replay replay_main.cpp scene_fuzz_target.cpp)
target_link_libraries(efgsim_fuzz_replay PRIVATE efgsim_scene efgsim_warnings)
if(EFGSIM_BUILD_TESTS)
  add_test(NAME SceneFuzz.ReplaySeedsAndRegressions
           COMMAND efgsim_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/seeds
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions ${PROJECT_SOURCE_DIR}/tests/bad_scenes)
  set_tests_properties(SceneFuzz.ReplaySeedsAndRegressions PROPERTIES LABELS unit)
endif()

if(EFGSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "EFGSIM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage feedback from the loader (and toml++, compiled from its header in this build).
  # Not from the engine: it would put a comparison hook into every loop of the physics tests
  # of the same build (measured together with -O1: the suite took 8 min 48 s, against about
  # 3 min without both), and the model checks are reached through the loader anyway.
  target_compile_options(efgsim_scene PRIVATE -fsanitize=fuzzer-no-link)
  add_executable(efgsim_scene_fuzzer scene_fuzz_target.cpp)
  target_compile_options(efgsim_scene_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_options(efgsim_scene_fuzzer PRIVATE -fsanitize=fuzzer)
  target_link_libraries(efgsim_scene_fuzzer PRIVATE efgsim_scene efgsim_warnings)
endif()

# The other targets, the same pattern (docs/reliability.md, docs/view.md): the view's HTTP request
# parser (tools/view/http_request.hpp), the inspect command language on a session of the joint
# scene, checkpoint loading, the study's --vary/--metric strings and the
# files --collect reads, compare's PNG reader. Each: efgsim_NAME_fuzz_replay over
# fuzz/NAME_seeds in every build (a ctest), efgsim_NAME_fuzzer with EFGSIM_FUZZ.
# efgsim_fuzz_pair(NAME LIBRARY TEST_NAME): the replay, its ctest and the libFuzzer binary.
function(efgsim_fuzz_pair name library test)
  add_executable(efgsim_${name}_fuzz_replay replay_main.cpp ${name}_fuzz_target.cpp)
  target_link_libraries(efgsim_${name}_fuzz_replay PRIVATE ${library} efgsim_warnings)
  target_compile_definitions(efgsim_${name}_fuzz_replay PRIVATE
                             EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(EFGSIM_BUILD_TESTS)
    add_test(NAME ${test} COMMAND efgsim_${name}_fuzz_replay
                                  ${CMAKE_CURRENT_SOURCE_DIR}/${name}_seeds)
    set_tests_properties(${test} PROPERTIES LABELS unit)
  endif()
  if(EFGSIM_FUZZ)
    add_executable(efgsim_${name}_fuzzer ${name}_fuzz_target.cpp)
    target_compile_options(efgsim_${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_options(efgsim_${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    target_link_libraries(efgsim_${name}_fuzzer PRIVATE ${library} efgsim_warnings)
    target_compile_definitions(efgsim_${name}_fuzzer PRIVATE
                               EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
endfunction()

efgsim_fuzz_pair(http efgsim_http HttpFuzz.ReplaySeeds)
efgsim_fuzz_pair(inspect efgsim_inspect_shell InspectFuzz.ReplaySeeds)
efgsim_fuzz_pair(checkpoint efgsim_inspect CheckpointFuzz.ReplaySeeds)
efgsim_fuzz_pair(study efgsim_study StudyFuzz.ReplaySeeds)
efgsim_fuzz_pair(png efgsim_tool_common PngFuzz.ReplaySeeds)
if(EFGSIM_FUZZ)
  # Coverage feedback from the code these targets reach (not the engine: see above).
  foreach(lib efgsim_http efgsim_inspect efgsim_inspect_shell efgsim_study efgsim_tool_common efgsim_render)
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
endif()
