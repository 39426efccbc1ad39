# The simulation engine: Eigen and the standard library only. It knows no file format and
# nothing of rendering.
add_library(efgsim_engine STATIC
  banded_ldlt.cpp
  beam.cpp
  drive.cpp
  drive_profile.cpp
  dynamics.cpp
  end_stop.cpp
  fem_shape.cpp
  generalized_alpha.cpp
  iteration_matrix.cpp
  load_history.cpp
  loads.cpp
  load_scale.cpp
  initial_motion.cpp
  mass_matrix.cpp
  mls_shape.cpp
  model.cpp
  modified_shape.cpp
  observables.cpp
  parameter_classes.cpp
  pin_joint.cpp
  point_mass.cpp
  reactions.cpp
  quadrature.cpp
  reissner_beam.cpp
  runge_kutta.cpp
  sincos.cpp
  small_lu.cpp
  strain_force.cpp
  shape_table.cpp
  simulator.cpp
  stop_events.cpp
  snapshot.cpp
  step_limit.cpp
  static_solver.cpp
  static_stability.cpp
  static_start.cpp
  strain_energy.cpp
  translational_joint.cpp
)
target_include_directories(efgsim_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(efgsim_engine PUBLIC Eigen3::Eigen PRIVATE efgsim_warnings)
