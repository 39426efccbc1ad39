#include "engine/static_solver.hpp"

#include <Eigen/SparseLU>
#include <cmath>
#include <sstream>

#include "engine/loads.hpp"
#include "engine/strain_energy.hpp"

namespace efgsim {
namespace {

// Unknowns z = [free parameters; Lagrange multipliers]. Residual and Jacobian of
//   P^T (f_int(d) + sum_pen alpha g g^T d + G^T mu - lambda f_ext) = 0,   G d = 0.
struct System {
  const Model& m;
  Eigen::VectorXd fext;
  int nFree, nLag;

  // Returns the scale of the force terms that were summed (internal, penalty, external), the
  // measure that round-off in the residual is relative to.
  double residual(const Eigen::VectorXd& d, const Eigen::VectorXd& mu, double lambda,
                  Eigen::VectorXd& r, Eigen::SparseMatrix<double>* J) const {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(m.fullSize);
    std::vector<Eigen::Triplet<double>> trip;
    strainEnergy(m, d, m.solver.linear, &f, J ? &trip : nullptr);
    double scale = std::max(f.norm(), lambda * fext.norm());
    f -= lambda * fext;
    Eigen::VectorXd fpen = Eigen::VectorXd::Zero(m.fullSize);
    std::vector<Eigen::Triplet<double>> out;
    r = Eigen::VectorXd::Zero(nFree + nLag);
    int lag = 0;
    for (const ConstraintRow& c : m.constraints) {
      double g = 0.0, gabs = 0.0;
      for (auto [i, v] : c.coeffs) {
        g += v * d[i];
        gabs += std::abs(v * d[i]);
      }
      if (c.method == BoundaryMethod::Penalty) {
        // g is computed with round-off eps * gabs, which the penalty amplifies.
        scale = std::max(scale, c.penalty * gabs);
        for (auto [i, v] : c.coeffs) {
          fpen[i] += c.penalty * v * g;
          if (J)
            for (auto [j, w] : c.coeffs) trip.emplace_back(i, j, c.penalty * v * w);
        }
      } else {
        const int row = nFree + lag;
        for (auto [i, v] : c.coeffs) {
          f[i] += v * mu[lag];
          const int fi = m.freeIndex[i];
          if (fi < 0) continue;
          if (J) {
            out.emplace_back(fi, row, v);
            out.emplace_back(row, fi, v);
          }
        }
        r[row] = g;
        ++lag;
      }
    }
    scale = std::max(scale, fpen.norm());
    f += fpen;
    for (int i = 0; i < m.fullSize; ++i)
      if (m.freeIndex[i] >= 0) r[m.freeIndex[i]] = f[i];
    if (J) {
      for (const auto& t : trip) {
        const int a = m.freeIndex[t.row()], b = m.freeIndex[t.col()];
        if (a >= 0 && b >= 0) out.emplace_back(a, b, t.value());
      }
      J->resize(nFree + nLag, nFree + nLag);
      J->setFromTriplets(out.begin(), out.end());
    }
    return scale;
  }
};

}  // namespace

StaticResult solveStatic(const Model& model) {
  StaticResult res;
  if (!model.joints.empty()) {
    res.message = "scenes with joints are solved dynamically (solver.kind = \"dynamic\")";
    return res;
  }
  System sys{model, externalLoad(model), model.freeSize, model.lagrangeCount()};
  res.d = Eigen::VectorXd::Zero(model.fullSize);
  res.multipliers = Eigen::VectorXd::Zero(sys.nLag);
  const bool linear = model.solver.linear;
  const int steps = linear ? 1 : std::max(1, model.solver.loadSteps);
  const int maxIt = linear ? 2 : std::max(1, model.solver.maxIterations);
  const double tol = model.solver.tolerance;
  Eigen::VectorXd r, dz;
  Eigen::SparseMatrix<double> J;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  for (int step = 1; step <= steps; ++step) {
    const double lambda = static_cast<double>(step) / steps;
    bool ok = false;
    for (int it = 0; it < maxIt; ++it) {
      const double scale = sys.residual(res.d, res.multipliers, lambda, r, &J);
      res.residual = r.norm() / std::max(scale, 1e-300);
      if (res.residual <= tol && !linear) {
        ok = true;
        break;
      }
      if (it == 0 || !linear) lu.compute(J);
      if (lu.info() != Eigen::Success) {
        res.message = "the tangent stiffness is singular (is the structure supported?)";
        return res;
      }
      dz = lu.solve(-r);
      ++res.iterations;
      double dmax = 0.0, dnorm = 0.0;
      for (int i = 0; i < model.fullSize; ++i)
        if (model.freeIndex[i] >= 0) {
          res.d[i] += dz[model.freeIndex[i]];
          dmax = std::max(dmax, std::abs(dz[model.freeIndex[i]]));
          dnorm = std::max(dnorm, std::abs(res.d[i]));
        }
      for (int k = 0; k < sys.nLag; ++k) res.multipliers[k] += dz[sys.nFree + k];
      if (!std::isfinite(dmax)) break;
      // A linear problem is solved by one factorisation (plus one step of iterative
      // refinement); its residual then sits at round-off, which penalty rows scale by alpha.
      // Newton also stops when the increment is far below the tolerance relative to d.
      if ((linear && it == 1) || dmax <= 1e-2 * tol * std::max(dnorm, 1e-300)) {
        const double s2 = sys.residual(res.d, res.multipliers, lambda, r, nullptr);
        res.residual = r.norm() / std::max(s2, 1e-300);
        ok = !linear || res.residual <= 1e-6;
        break;
      }
    }
    if (!ok) {
      const double scale = sys.residual(res.d, res.multipliers, lambda, r, nullptr);
      res.residual = r.norm() / std::max(scale, 1e-300);
      std::ostringstream s;
      if (linear) {
        s << "the linear system is ill-conditioned: relative residual " << res.residual
          << " after one step of iterative refinement";
        res.message = s.str();
        return res;
      }
      s << "Newton did not converge in load step " << step << " of " << steps
        << " (load factor " << lambda << ") after " << maxIt
        << " iterations; relative residual " << res.residual << " > tolerance " << tol;
      res.message = s.str();
      return res;
    }
    res.loadStepsDone = step;
  }
  res.converged = true;
  return res;
}

}  // namespace efgsim
