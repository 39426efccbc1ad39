# Fuzzing the scene loader and the --set parser (docs/reliability.md).
# Every build replays each fuzz target over its seeds (and the scene target over the regression
# cases and the bad scenes) as a ctest. Without EFGSIM_FUZZ (GCC) a replay binary
# (replay_main.cpp) runs the target once per file; with it (clang) the libFuzzer binary itself
# does, with -runs=0 (each input once, its leak check included), so that the sanitizer build
# does not compile every target twice.
# efgsim_fuzz_replay_test(TEST_NAME REPLAY_TARGET FUZZER_TARGET DIR...)
function(efgsim_fuzz_replay_test test replay fuzzer)
  if(NOT EFGSIM_BUILD_TESTS)
    return()
  endif()
  if(EFGSIM_FUZZ)
    add_test(NAME ${test} COMMAND ${fuzzer} -runs=0
                                  -artifact_prefix=${CMAKE_CURRENT_BINARY_DIR}/replay-${fuzzer}- ${ARGN})
  else()
    add_test(NAME ${test} COMMAND ${replay} ${ARGN})
  endif()
  set_tests_properties(${test} PROPERTIES LABELS unit)
endfunction()

if(NOT EFGSIM_FUZZ)
  add_executable(efgsim_fuzz_replay replay_main.cpp scene_fuzz_target.cpp)
  target_link_libraries(efgsim_fuzz_replay PRIVATE efgsim_scene efgsim_warnings)
endif()
efgsim_fuzz_replay_test(SceneFuzz.ReplaySeedsAndRegressions efgsim_fuzz_replay efgsim_scene_fuzzer
                        ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${CMAKE_CURRENT_SOURCE_DIR}/regressions
                        ${PROJECT_SOURCE_DIR}/tests/bad_scenes)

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
# efgsim_fuzz_pair(NAME LIBRARY TEST_NAME): the replay (or the libFuzzer binary), its ctest.
function(efgsim_fuzz_pair name library test)
  if(NOT EFGSIM_FUZZ)
    add_executable(efgsim_${name}_fuzz_replay replay_main.cpp ${name}_fuzz_target.cpp)
    target_link_libraries(efgsim_${name}_fuzz_replay PRIVATE ${library} efgsim_warnings)
    target_compile_definitions(efgsim_${name}_fuzz_replay PRIVATE
                               EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  efgsim_fuzz_replay_test(${test} efgsim_${name}_fuzz_replay efgsim_${name}_fuzzer
                          ${CMAKE_CURRENT_SOURCE_DIR}/${name}_seeds)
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
