include(GoogleTest)

add_executable(efgsim_tests
  banded_ldlt_test.cpp
  checkpoint_load_test.cpp
  contact_events_test.cpp
  child_process.cpp
  cli_test.cpp
  compare_test.cpp
  drive_test.cpp
  dynamics_test.cpp
  generalized_alpha_test.cpp
  engine_parts_test.cpp
  extremes_test.cpp
  fault_support.cpp
  failure_diagnosis_test.cpp
  flying_spaghetti_test.cpp
  gravity_mass_test.cpp
  http_server_test.cpp
  joint_extremes_test.cpp
  fem_shape_test.cpp
  gl_backend_test.cpp
  inspect_session_test.cpp
  initial_motion_test.cpp
  mls_shape_test.cpp
  number_text_test.cpp
  model_contents_test.cpp
  modified_shape_test.cpp
  output_faults_test.cpp
  output_paths_test.cpp
  pin_joint_test.cpp
  png_fixtures.cpp
  png_read_test.cpp
  quadrature_test.cpp
  reissner_beam_test.cpp
  render_formats_test.cpp
  scene_loader_test.cpp
  session_faults_test.cpp
  sincos_test.cpp
  small_lu_test.cpp
  yuv420_test.cpp
  snapshot_test.cpp
  static_boundary_methods_test.cpp
  static_cantilever_test.cpp
  static_nonlinear_test.cpp
  static_stability_test.cpp
  step_limit_test.cpp
  step_reference_test.cpp
  study_cli_test.cpp
  study_pivot_test.cpp
  study_reference_test.cpp
  study_test.cpp
  test_support.cpp
  translational_joint_test.cpp
  view_cli_test.cpp
  view_test.cpp
)
# In the sanitizer build the test files themselves get AddressSanitizer only: UBSan's checks are
# for efgsim's code (engine, io, render, tools: all instrumented, also when a test calls it),
# and on the test files, which instantiate Eigen's dense solvers for their references, they cost
# a third of the compile (step_limit_test.cpp: 21 s with, 14 s without), the CI's longest part.
# The price: an inline function of efgsim's headers that a test file also compiles may run
# unchecked (the linker keeps one of the copies); everything compiled out of line is checked.
if(EFGSIM_SANITIZE)
  target_compile_options(efgsim_tests PRIVATE -fno-sanitize=undefined)
endif()
# The test files at -O1: what they compute themselves (set-up, references, comparisons) is light
# beside the engine they call, which keeps its build type's optimization. Compiling them is
# most of a clean build (CI's): -O1 takes a quarter to a third off each file
# (translational_joint_test.cpp 18.3 -> 14.8 s, cli_test.cpp 14.9 -> 10.2 s with GCC 12).
target_compile_options(efgsim_tests PRIVATE -O1)
efgsim_precompile(efgsim_tests <gtest/gtest.h> <Eigen/Dense> <fmt/format.h> <nlohmann/json.hpp>
                  <filesystem> <fstream> <string> <vector> <cmath> <functional>)
target_link_libraries(efgsim_tests PRIVATE efgsim_scene efgsim_study efgsim_inspect efgsim_http efgsim_view
                                           GTest::gtest_main efgsim_warnings)
target_compile_definitions(efgsim_tests PRIVATE
  EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EFGSIM_BINARY="$<TARGET_FILE:efgsim>")
add_dependencies(efgsim_tests efgsim)
# ctest labels by kind, so that a developer runs the part they touch (ctest -L physics):
#   physics  the solvers against closed forms and the paper's scenes
#   cli      the efgsim binary: commands, messages, exit statuses, outputs
#   render   snapshots and PNG images
#   unit     everything else (shape functions, quadrature, loader, study plan, session, ...),
#            also every suite not named below, so that no test is left out of ctest; the view's
#            HTTP layer (HttpRequest, HttpServer, FrameChannel) is unit this way, on purpose.
set(efgsim_physics_suites FreeVibration RigidRotation Rk4 Simulator FlyingSpaghetti
    TranslationalJoint Cantilever PatchTest BoundaryMethods NonlinearStatics StaticStability
    StepLimit StepReference Extremes JointExtremes PinJoint InitialMotion Pendulum PointMass Gravity Reactions
    DriveProfile Drive RunFailure LoadScale)
set(efgsim_cli_suites Cli Compare StudyCli StudyPivot OutputFaults OutputPath OutputPaths
    Movies/RenderFormats RenderFormatsRefusal RenderFormatsFrameTimes RenderFormatsParaView
    SceneMovies SessionFaults StudyFaults)
set(efgsim_render_suites Snapshot PngRead GlBackend Yuv420)
# The longest physics tests (7-21 s each under AddressSanitizer, 1-3 s in Release) are labelled
# `long` instead (ctest -L 'physics|long' runs all physics): the sanitizer run skips them (tools/scripts/sanitize-and-fuzz.sh). Each is a
# convergence or accuracy check whose code paths shorter tests of the same suites run under
# the sanitizers too; in Release they run with everything else.
set(efgsim_long_tests FreeVibration.SimplySupportedBendingFrequencyMatchesTimoshenko
    FlyingSpaghetti.EfgAndFemAgreeOnTheTip TranslationalJoint.StiffLimitMatchesRigidSliderCrank
    PinJoint.StiffFourBarSatisfiesFreudensteinsEquation
    BoundaryMethods.SmallTipForceConvergesToTimoshenko
    Drive.SpinUpTorqueIsTheRateOfAngularMomentumAndTheBeamStretchesAsARotatingBar)
list(JOIN efgsim_long_tests ":" efgsim_long_filter)
set(efgsim_labelled_filters "")
foreach(kind physics cli render)
  list(TRANSFORM efgsim_${kind}_suites APPEND ".*" OUTPUT_VARIABLE filters)
  list(JOIN filters ":" filter)
  if(kind STREQUAL "physics")
    set(filter "${filter}-${efgsim_long_filter}")
  endif()
  gtest_discover_tests(efgsim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${filter}"
                       PROPERTIES LABELS ${kind})
  list(APPEND efgsim_labelled_filters ${filters})
endforeach()
gtest_discover_tests(efgsim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${efgsim_long_filter}"
                     PROPERTIES LABELS long)
# efgsim view's API (render: a GL context drawing thousands of frames). In the sanitizer build
# llvmpipe evicts shader variants from such a context's cache, and LLVM 15 frees the MCJIT
# engine's MemoryBuffer with free() after allocating it with operator new(nothrow): an
# alloc-dealloc mismatch inside libLLVM, which ASan cannot suppress by library. For these tests
# only, that one check is off (every other ASan check and UBSan stay on).
gtest_discover_tests(efgsim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "ViewApi.*"
                     PROPERTIES LABELS render ENVIRONMENT "ASAN_OPTIONS=alloc_dealloc_mismatch=0")
list(APPEND efgsim_labelled_filters "ViewApi.*")
# The view's command line (label cli): its efgsim view child draws with llvmpipe too.
gtest_discover_tests(efgsim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "ViewCli.*"
                     PROPERTIES LABELS cli ENVIRONMENT "ASAN_OPTIONS=alloc_dealloc_mismatch=0")
list(APPEND efgsim_labelled_filters "ViewCli.*")
list(JOIN efgsim_labelled_filters ":" filter)
gtest_discover_tests(efgsim_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${filter}"
                     PROPERTIES LABELS unit)

# The bad-scene corpus in a binary of its own: it watches allocations with its own operator new.
add_executable(efgsim_bad_scenes_test bad_scenes_test.cpp)
target_link_libraries(efgsim_bad_scenes_test PRIVATE efgsim_scene GTest::gtest_main efgsim_warnings)
target_compile_definitions(efgsim_bad_scenes_test PRIVATE
  EFGSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EFGSIM_BINARY="$<TARGET_FILE:efgsim>")
add_dependencies(efgsim_bad_scenes_test efgsim)
gtest_discover_tests(efgsim_bad_scenes_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
