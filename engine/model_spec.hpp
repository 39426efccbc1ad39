#pragma once
// A plain description of what to model, filled by a scene loader (or by hand in a test) and
// turned into a Model once. Units are consistent but free: the scene chooses them.
#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/load_history.hpp"
#include "engine/reissner_beam.hpp"

namespace efgsim {

enum class SolverKind { Static, Dynamic };
enum class ShapeMethod { Efg, Fem };
// How essential boundary conditions are imposed (paper Sec. 6.1 compares the three for EFG).
enum class BoundaryMethod {
  Modified,  // modified shape function N*: fix the physical value as in FEM (Sec. 3)
  Penalty,   // plain N, penalty factor alpha times the squared constraint
  Lagrange,  // plain N, Lagrange multipliers
};

struct DiscretizationSpec {
  ShapeMethod method = ShapeMethod::Efg;
  std::vector<double> nodes;  // material coordinates of the nodes, 0 .. L [length]
  std::vector<double> cells;  // background cell boundaries, 0 .. L [length] (FEM: the nodes)
  double support = 0.0;       // EFG support radius r [length]
  int gauss = 3;              // Gauss points per cell for bending and mass
  int reducedGauss = 0;       // Gauss points per cell for axial and shear terms; 0: default
                              // (1 for FEM as Simo and Vu-Quoc, `gauss` for EFG)
  BoundaryMethod boundary = BoundaryMethod::Modified;
  double penalty = 0.0;  // penalty factor alpha [force/length]; 0: scale-aware default
};

struct BeamSpec {
  std::string name;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // undeformed start point [length]
  Eigen::Vector2d end = Eigen::Vector2d::Zero();    // undeformed end point [length]
  Section section;
  double rhoA = 0.0;  // mass per unit length A_rho (Eq. 40) [mass/length]
  double rhoI = 0.0;  // rotary inertia per unit length I_rho (Eq. 40) [mass length]
  DiscretizationSpec disc;
};

// A support fixes some of u, v, psi of a beam at a material coordinate (usually an end). A
// roller (`slide`) lets the point move only along a direction: -c_y u + c_x v = 0.
struct SupportSpec {
  int beam = 0;
  double at = 0.0;                               // material coordinate [length]
  std::array<bool, 3> fix{false, false, false};  // u, v, psi
  std::string key;                               // scene key path, for error messages
  std::string name;  // optional; a named support's reaction is in the history
  bool hasSlide = false;
  Eigen::Vector2d slide = Eigen::Vector2d::UnitX();  // roller direction c (any length)
};

// External dead loads in the global frame.
struct LoadSpec {
  enum class Kind { Point, Distributed } kind = Kind::Point;
  int beam = 0;
  double at = 0.0;                                  // point loads: material coordinate [length]
  Eigen::Vector2d force = Eigen::Vector2d::Zero();  // point force [force]
  double moment = 0.0;                          // point moment, counter-clockwise [force length]
  Eigen::Vector2d q = Eigen::Vector2d::Zero();  // distributed force [force/length]
  double m = 0.0;                               // distributed moment [force]
  LoadHistory history;                          // time factor (dynamics)
  std::string key;
};

// A spring that stops a slider at the ends of its rail (paper Sec. 6.3).
struct EndStopSpec {
  bool enabled = false;
  double stiffness = 1e9;  // k [force/length]
  double gap = 0.0;        // engages within this distance of a rail end [length]; 0: L_N/20000
};

// Translational joint (paper Sec. 4): a point of beam `slider` (M) slides without friction
// along the deformed axis of beam `rail` (N); the rotation of M there is free.
struct JointSpec {
  std::string name;
  int slider = 0;         // beam M
  double sliderAt = 0.0;  // material coordinate of the slider point on M [length]
  int rail = 0;           // beam N
  bool hasAlpha = false;
  double alpha = 0.0;  // initial angle from N's axis to M's axis (Eq. 29) [rad]
  EndStopSpec stop;
  std::string key;
};

// A pin (revolute: the two points' positions coincide, rotations free) or a weld (rigid:
// positions and rotations coincide) between two beam points that coincide in the reference
// geometry. Both constraints are linear in the parameters and eliminated once
// (engine/pin_joint.hpp).
struct PinSpec {
  enum class Kind { Revolute, Rigid } kind = Kind::Revolute;
  std::string name;
  int beamA = 0, beamB = 0;
  double atA = 0.0, atB = 0.0;  // material coordinates on each beam [length]
  std::string key;
};

// A rigid point mass attached to a beam point: translational mass m and rotary inertia J
// about the point, added to the mass matrix at the point's physical parameters.
struct MassSpec {
  std::string name;
  int beam = 0;
  double at = 0.0;  // material coordinate [length]
  double m = 0.0;   // mass [mass]
  double J = 0.0;   // rotary inertia about the point [mass length^2]
  std::string key;  // scene key path, for error messages
};

// A drive (issue 13): one component (u, v or phi) of a beam point prescribed in time,
// d = d_ref + g(t) (engine/drive_profile.hpp), a rheonomic constraint eliminated like a support
// whose value moves (engine/drive.hpp). The point needs a physical parameter (modified EFG or a
// FEM node) that no support fixes.
struct DriveSpec {
  std::string name;
  int beam = 0;
  double at = 0.0;    // material coordinate [length]
  int component = 2;  // 0 u, 1 v, 2 phi
  bool hasTable = false;
  double rate = 0.0;                       // [length/time] or [rad/time]
  double rampTime = 0.0;                   // T [time]; 0: the rate from t = 0
  std::vector<double> tableT, tableValue;  // table = { t = [...], value = [...] }
  std::string key;
};

// [initial]: the state at t = 0. By default at rest and undeformed; otherwise a rigid motion
// of the whole scene, the velocity field v(X) = velocity + omega e_z x (X - about), which must
// be consistent with the supports and joints (engine/initial_motion.hpp).
struct InitialSpec {
  bool given = false;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // [length/time]
  double angularVelocity = 0.0;                        // omega, counter-clockwise [rad/time]
  Eigen::Vector2d about = Eigen::Vector2d::Zero();     // [length]
  bool isStatic = false;  // start at rest from the static equilibrium (engine/static_start.hpp)
  std::string key = "initial";
};

struct SolverSpec {
  SolverKind kind = SolverKind::Static;
  bool linear = false;      // the linearised Timoshenko beam instead of Eq. 41 (static and
                            // dynamic: a linear model for tests of the integrators)
  int loadSteps = 10;       // static nonlinear: equal load increments
  int maxIterations = 30;   // Newton iterations: per load step (static), per step (implicit)
  double tolerance = 1e-9;  // Newton convergence: static, the relative residual; implicit, the
                            // displacement of a correction relative to the scene's size
                            // (engine/generalized_alpha.hpp)
  double dt = 1e-3;         // dynamic: time step [time] (initial step if adaptive)
  bool autoDt = false;      // dt = "auto": the Simulator replaces dt by a fraction of the
                            // stability limit at t = 0 (engine/step_limit.hpp)
  double tEnd = 1.0;        // dynamic: end time [time]
  enum class Integrator { Rk4, DormandPrince54, GeneralizedAlpha } integrator = Integrator::Rk4;
  // Generalized-alpha (Chung and Hulbert 1993): the spectral radius at omega dt -> infinity,
  // in [0, 1]; 1 is the trapezoidal rule (no numerical damping).
  double rhoInf = 0.9;
  // Its Newton iteration matrix M + beta' h^2 K: refreshed only when the convergence slows
  // (modified Newton), or at every iteration (full Newton).
  enum class NewtonUpdate { Modified, Full } newtonUpdate = NewtonUpdate::Modified;
  // A step whose Newton fails is redone as two halves, down to dt / 2^stepHalvings, before
  // the run fails (the steps stay on the dt grid).
  int stepHalvings = 6;
  double rtol = 1e-6;     // adaptive: relative tolerance
  double atol = 1e-9;     // adaptive: absolute tolerance [length, rad and per time]
  double outputDt = 0.0;  // history interval [time]; 0: every step up to 2000 rows
  // Mass matrix of a scene with joints: the exact M(q) = J^T M_full J with its
  // velocity-quadratic terms, or the paper's constant M (M(q0), no quadratic terms).
  enum class JointMass { Exact, Constant } jointMass = JointMass::Exact;
  // How a base step with an engaged end stop is integrated: RK4 sub-steps resolving the
  // stop's frequency, or an impulse (multirate) split: slow forces as half kicks around the
  // exact flow of the stop spring (docs/joint-dynamics.md).
  enum class StopIntegration { Substeps, Impulse } stopIntegration = StopIntegration::Substeps;
};

struct ModelSpec {
  std::vector<BeamSpec> beams;
  std::vector<SupportSpec> supports;
  std::vector<LoadSpec> loads;
  std::vector<JointSpec> joints;  // translational
  std::vector<PinSpec> pins;      // revolute and rigid
  std::vector<MassSpec> masses;
  std::vector<DriveSpec> drives;
  bool hasGravity = false;                            // no gravity unless the scene gives one
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();  // acceleration g [length/time^2]
  InitialSpec initial;
  SolverSpec solver;
};

// A description that cannot be modelled; `key` is the scene key path at fault
// (e.g. "beam.cantilever.discretization.support") so that a loader can say where it is.
struct ModelError : std::runtime_error {
  ModelError(std::string k, const std::string& what)
      : std::runtime_error(what), key(std::move(k)) {}
  std::string key;
};

}  // namespace efgsim
