include(GoogleTest)

add_executable(efgsim_tests
  cli_test.cpp
  dynamics_test.cpp
  extremes_test.cpp
  flying_spaghetti_test.cpp
  joint_extremes_test.cpp
  fem_shape_test.cpp
  mls_shape_test.cpp
  model_contents_test.cpp
  modified_shape_test.cpp
  quadrature_test.cpp
  reissner_beam_test.cpp
  scene_loader_test.cpp
  snapshot_test.cpp
  static_cantilever_test.cpp
  static_nonlinear_test.cpp
  step_limit_test.cpp
  test_support.cpp
  translational_joint_test.cpp
)
target_link_libraries(efgsim_tests PRIVATE efgsim_scene GTest::gtest_main efgsim_warnings)
target_compile_definitions(efgsim_tests PRIVATE
  EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EFGSIM_BINARY="$<TARGET_FILE:efgsim>")
add_dependencies(efgsim_tests efgsim)
gtest_discover_tests(efgsim_tests DISCOVERY_TIMEOUT 60)
