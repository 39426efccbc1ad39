#include "engine/initial_motion.hpp"

#include <cmath>
#include <sstream>

namespace efgsim {
namespace {

const char* kComponent[3] = {"u", "v", "phi"};

// The field's (udot, vdot, psidot) at the reference point X.
Eigen::Vector3d rigidVelocity(const InitialSpec& in, const Eigen::Vector2d& X) {
  const Eigen::Vector2d r = X - in.about;
  const double w = in.angularVelocity;
  return {in.velocity.x() - w * r.y(), in.velocity.y() + w * r.x(), w};
}

[[noreturn]] void refuse(const Model& m, int beam, double x, int c, double value,
                         const std::string& why) {
  std::ostringstream msg;
  msg.precision(6);
  msg << "the rigid motion violates the constraints: at x = " << x << " of beam '"
      << m.beams[beam].name << "' " << why << " " << kComponent[c] << "dot = " << value
      << " (residual " << std::abs(value) << ")";
  const InitialSpec& in = m.initial;
  const bool turning = in.angularVelocity != 0.0 && in.velocity.isZero();
  throw ModelError(in.key + (turning ? ".angular_velocity" : ".velocity"), msg.str());
}

}  // namespace

Eigen::VectorXd initialVelocity(const Model& m) {
  Eigen::VectorXd qdot = Eigen::VectorXd::Zero(m.freeSize);
  if (!m.initial.given) return qdot;
  const InitialSpec& in = m.initial;
  double scale = in.velocity.norm();
  for (const Beam& b : m.beams)
    scale = std::max(
        scale, std::abs(in.angularVelocity) * std::max((b.start - in.about).norm(),
                                                       (b.reference(b.length) - in.about).norm()));
  const double tol = 1e-12 * std::max(scale, 1e-300);
  std::vector<char> set(m.freeSize, 0);
  for (int bi = 0; bi < static_cast<int>(m.beams.size()); ++bi) {
    const Beam& b = m.beams[bi];
    for (int j = 0; j < b.nodes(); ++j) {
      const double x = b.shape->physicalPoint(j).value_or(b.shape->nodePosition(j));
      const Eigen::Vector3d v = rigidVelocity(in, b.reference(x));
      for (int c = 0; c < 3; ++c) {
        const int i = b.offset + 3 * j + c, k = m.freeIndex[i];
        if (k == -2) continue;  // a slider point: moves with its rail, xidot = 0
        if (k == -1) {
          if (std::abs(v[c]) > tol) refuse(m, bi, x, c, v[c], "a support fixes");
          continue;
        }
        const double value = v[c] / m.freeScale[i];
        if (!set[k]) {
          qdot[k] = value;
          set[k] = 1;
        } else if (std::abs(m.freeScale[i] * qdot[k] - v[c]) > tol) {
          refuse(m, bi, x, c, v[c] - m.freeScale[i] * qdot[k],
                 "a joint or roller ties it to another parameter: the difference of");
        }
      }
    }
  }
  // Supports with plain MLS (penalty, Lagrange rows G d = 0) need G ddot = 0 too.
  for (const ConstraintRow& row : m.constraints) {
    double g = 0.0, size = 0.0;
    for (auto [i, c] : row.coeffs) {
      const int k = m.freeIndex[i];
      if (k >= 0) g += c * m.freeScale[i] * qdot[k];
      size += std::abs(c);
    }
    if (std::abs(g) > tol * size)
      throw ModelError(in.key + ".velocity",
                       "the rigid motion violates the constraints: support '" + row.key +
                           "' would move at " + std::to_string(g) + " (residual " +
                           std::to_string(std::abs(g)) + ")");
  }
  return qdot;
}

}  // namespace efgsim
