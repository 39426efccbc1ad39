#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cmath>
#include <random>

#include "engine/strain_energy.hpp"
#include "tests/test_support.hpp"

using namespace efgsim;

namespace {

const Section kSection{1e4, 5e3, 100.0};

Model oneBeam(ShapeMethod method, BoundaryMethod boundary, double angle, int nodes = 9) {
  ModelSpec spec;
  spec.beams.push_back(test::straightBeam("b", 10.0, angle, nodes, method, 2.6, kSection));
  spec.beams[0].disc.boundary = boundary;
  return Model::build(spec);
}

// Parameters of a rigid motion: rotation theta about c, then translation t. Because the shape
// functions reproduce linear fields, nodal parameters that are the rigid field at the nodes
// reproduce the rigid field everywhere.
Eigen::VectorXd rigidMotion(const Model& m, double theta, Eigen::Vector2d c, Eigen::Vector2d t) {
  Eigen::VectorXd d(m.fullSize);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(theta).toRotationMatrix();
  const Beam& b = m.beams[0];
  for (int i = 0; i < b.nodes(); ++i) {
    const Eigen::Vector2d X = b.reference(b.shape->parameterPoint(i));
    d.segment<2>(3 * i) = (R - Eigen::Matrix2d::Identity()) * (X - c) + t;
    d[3 * i + 2] = theta;
  }
  return d;
}

Eigen::VectorXd randomState(int n, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = u(rng);
  return d;
}

Eigen::VectorXd force(const Model& m, const Eigen::VectorXd& d, bool linear = false) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.fullSize);
  strainEnergy(m, d, linear, &f, nullptr);
  return f;
}

Eigen::MatrixXd tangent(const Model& m, const Eigen::VectorXd& d, bool linear = false) {
  std::vector<Eigen::Triplet<double>> t;
  strainEnergy(m, d, linear, nullptr, &t);
  Eigen::SparseMatrix<double> K(m.fullSize, m.fullSize);
  K.setFromTriplets(t.begin(), t.end());
  return Eigen::MatrixXd(K);
}

}  // namespace

// Eq. 41 against the definition: eps = r'.t - 1, gamma = r'.n with t, n the section's axes.
TEST(ReissnerBeam, StrainsAreThoseOfEq41) {
  const double phi0 = 0.3;
  const LocalVars a(0.1, -0.2, 0.7, 0.05);
  const Eigen::Vector2d rp(std::cos(phi0) + a[0], std::sin(phi0) + a[1]);
  const double th = phi0 + a[2];
  const Eigen::Vector2d t(std::cos(th), std::sin(th)), n(-std::sin(th), std::cos(th));
  const Strains s = reissnerStrains(phi0, a);
  EXPECT_NEAR(s.eps, rp.dot(t) - 1.0, 1e-15);
  EXPECT_NEAR(s.gamma, rp.dot(n), 1e-15);
  EXPECT_EQ(s.kappa, a[3]);
}

// strainsAt (what the ParaView frames hold) at points between the nodes: parameters that are a
// linear field at the nodes reproduce it, here a uniform stretch e0 of the plane and a section
// rotation psi = k x, so r' = (1 + e0) t0 and, by Eq. 41 with theta = phi0 + k x,
// eps = (1 + e0) cos(k x) - 1, gamma = -(1 + e0) sin(k x), kappa = k.
TEST(ReissnerBeam, StrainsAtAPointOfALinearFieldAreItsClosedForm) {
  const double e0 = 0.03, k = 0.05, phi0 = 0.4;
  for (auto method : {ShapeMethod::Efg, ShapeMethod::Fem}) {
    const Model m = oneBeam(method, BoundaryMethod::Modified, phi0);
    const Beam& b = m.beams[0];
    Eigen::VectorXd d(m.fullSize);
    for (int i = 0; i < b.nodes(); ++i) {
      const double x = b.shape->parameterPoint(i);
      d.segment<2>(3 * i) = e0 * (b.reference(x) - b.start);
      d[3 * i + 2] = k * x;
    }
    for (double x : {0.0, 1.3, 5.01, 9.99, 10.0}) {
      const Strains s = strainsAt(b, d, x);
      EXPECT_NEAR(s.eps, (1.0 + e0) * std::cos(k * x) - 1.0, 1e-12) << x;
      EXPECT_NEAR(s.gamma, -(1.0 + e0) * std::sin(k * x), 1e-12) << x;
      EXPECT_NEAR(s.kappa, k, 1e-12) << x;
    }
  }
}

// A rigid translation and a large rotation store no strain energy and give no internal force.
TEST(ReissnerBeam, RigidBodyMotionHasZeroStrainEnergy) {
  for (auto [method, bm] : {std::pair{ShapeMethod::Efg, BoundaryMethod::Modified},
                            std::pair{ShapeMethod::Efg, BoundaryMethod::Penalty},
                            std::pair{ShapeMethod::Fem, BoundaryMethod::Modified}}) {
    const Model m = oneBeam(method, bm, 0.4);
    for (double theta : {0.0, 0.8, 2.5, -3.0, 7.0}) {
      const Eigen::VectorXd d = rigidMotion(m, theta, {3.0, -1.0}, {12.0, -4.5});
      Eigen::VectorXd f = Eigen::VectorXd::Zero(m.fullSize);
      const double W = strainEnergy(m, d, false, &f, nullptr);
      // Energy scale of a unit strain: EA L / 2 = 5e4; round-off in the strains is ~1e-15.
      EXPECT_LT(W, 1e-20 * 5e4) << "theta = " << theta;
      EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-9) << "theta = " << theta;
    }
  }
}

// The internal force is the gradient of the energy, and the tangent the Jacobian of the force.
TEST(ReissnerBeam, TangentStiffnessMatchesFiniteDifferences) {
  for (auto method : {ShapeMethod::Efg, ShapeMethod::Fem}) {
    const Model m = oneBeam(method, BoundaryMethod::Modified, 0.7, 7);
    const Eigen::VectorXd d = randomState(m.fullSize, 0.5, 11);
    const Eigen::VectorXd f = force(m, d);
    const Eigen::MatrixXd K = tangent(m, d);
    const double h = 1e-6;
    for (int j = 0; j < m.fullSize; ++j) {
      Eigen::VectorXd dp = d, dm = d;
      dp[j] += h;
      dm[j] -= h;
      const double fdEnergy = (strainEnergy(m, dp, false, nullptr, nullptr) -
                               strainEnergy(m, dm, false, nullptr, nullptr)) /
                              (2 * h);
      EXPECT_NEAR(f[j], fdEnergy, 1e-5 * (1.0 + std::abs(f[j]))) << "param " << j;
      const Eigen::VectorXd fdForce = (force(m, dp) - force(m, dm)) / (2 * h);
      for (int i = 0; i < m.fullSize; ++i)
        EXPECT_NEAR(K(i, j), fdForce[i], 1e-5 * (1.0 + K.col(j).cwiseAbs().maxCoeff()))
            << "K(" << i << ", " << j << ")";
    }
    EXPECT_LT((K - K.transpose()).cwiseAbs().maxCoeff(), 1e-9 * K.cwiseAbs().maxCoeff());
  }
}

// The linearised beam is the tangent at the undeformed state, and agrees with the nonlinear
// energy to second order for small displacements.
TEST(ReissnerBeam, LinearisedFormIsTheTangentAtRest) {
  const Model m = oneBeam(ShapeMethod::Efg, BoundaryMethod::Modified, -0.9);
  const Eigen::MatrixXd K0 = tangent(m, Eigen::VectorXd::Zero(m.fullSize));
  const Eigen::MatrixXd Klin = tangent(m, randomState(m.fullSize, 0.3, 5), true);
  EXPECT_LT((K0 - Klin).cwiseAbs().maxCoeff(), 1e-12 * K0.cwiseAbs().maxCoeff());
  const Eigen::VectorXd d = randomState(m.fullSize, 1.0, 3);
  for (double s : {1e-3, 1e-4}) {
    const double Wn = strainEnergy(m, s * d, false, nullptr, nullptr);
    const double Wl = strainEnergy(m, s * d, true, nullptr, nullptr);
    EXPECT_NEAR(Wl, 0.5 * (s * d).dot(K0 * (s * d)), 1e-12 * Wl);
    EXPECT_LT(std::abs(Wn - Wl), 50.0 * s * Wl) << "third-order remainder, s = " << s;
  }
}

// The windows of consecutive nodes hold exactly the compressed rows' N and N' (zeros
// elsewhere), for EFG with its modified ends, plain EFG and FEM.
TEST(ShapeTableWindows, HoldTheCompressedRowsAndNothingElse) {
  for (const ShapeMethod method : {ShapeMethod::Efg, ShapeMethod::Fem})
    for (const BoundaryMethod boundary : {BoundaryMethod::Modified, BoundaryMethod::Penalty}) {
      if (method == ShapeMethod::Fem && boundary != BoundaryMethod::Modified) continue;
      const Model m = oneBeam(method, boundary, 0.3, 21);
      const ShapeTable& t = *m.beams[0].bending;
      ASSERT_GT(t.width, 0);
      const int n = m.beams[0].nodes();
      EXPECT_LE(t.nodes, n);
      for (int g = 0; g < t.points(); ++g) {
        ASSERT_GE(t.first[g], 0);
        ASSERT_LE(t.first[g] + t.width, t.nodes);
        Eigen::VectorXd N = Eigen::VectorXd::Zero(n), dN = N;
        for (int k = t.start[g]; k < t.start[g + 1]; ++k) {
          N[t.index[k]] += t.N[k];
          dN[t.index[k]] += t.dN[k];
        }
        Eigen::VectorXd Nw = Eigen::VectorXd::Zero(n), dNw = Nw;
        for (int k = 0; k < t.width; ++k) {
          Nw[t.first[g] + k] = t.Nw[static_cast<std::size_t>(g) * t.width + k];
          dNw[t.first[g] + k] = t.dNw[static_cast<std::size_t>(g) * t.width + k];
        }
        EXPECT_EQ(N, Nw) << "point " << g;
        EXPECT_EQ(dN, dNw) << "point " << g;
      }
    }
}

// The windows stay as wide as a point's support, however many nodes the beam has (the cost
// per step linear in nodes): the modified shape function's exact zeros at the far end's node
// once made every window the whole beam, a step quadratic in nodes.
TEST(ShapeTableWindows, AreAsWideAsASupportNotTheBeam) {
  for (const int nodes : {21, 161}) {
    const Model m = oneBeam(ShapeMethod::Efg, BoundaryMethod::Modified, 0.0, nodes);
    const ShapeTable& t = *m.beams[0].bending;
    int most = 0;
    for (int g = 0; g < t.points(); ++g) most = std::max(most, t.start[g + 1] - t.start[g]);
    EXPECT_LE(t.width, most) << nodes << " nodes";
    EXPECT_EQ(t.nodes, nodes);
  }
}

// The explicit step's staged force (engine/strain_force.hpp) against the integral of
// integrateStrain, an independent order of the same sums with libm's sin and cos: the same to
// round-off, for large deformations and rotations of many turns, and with the reduced
// integration of FEM's axial and shear terms (two tables).
TEST(ReissnerBeam, StagedInternalForceIsTheIntegralToRoundOff) {
  for (const ShapeMethod method : {ShapeMethod::Efg, ShapeMethod::Fem}) {
    const Model m = oneBeam(method, BoundaryMethod::Modified, 0.7, 15);
    StrainWorkspace ws = reserveStrain(m);
    for (unsigned seed = 1; seed <= 20; ++seed) {
      Eigen::VectorXd d = randomState(m.fullSize, 0.5, seed);
      for (int i = 2; i < m.fullSize; i += 3) d[i] *= 40.0 * seed;  // psi of up to 400 rad
      Eigen::VectorXd fStaged = Eigen::VectorXd::Zero(m.fullSize);
      const double energyStaged = internalForce(m, d, &fStaged, ws);
      EXPECT_EQ(internalForce(m, d, nullptr, ws), energyStaged);  // the energy alone
      StrainWorkspace unsized;  // not from reserveStrain: sized on first use, never overrun
      Eigen::VectorXd fUnsized = Eigen::VectorXd::Zero(m.fullSize);
      EXPECT_EQ(internalForce(m, d, &fUnsized, unsized), energyStaged);
      EXPECT_EQ(fUnsized, fStaged);
      Eigen::VectorXd fRef = Eigen::VectorXd::Zero(m.fullSize);
      const double energyRef = strainEnergy(m, d, false, &fRef, nullptr);
      EXPECT_NEAR(energyStaged, energyRef, 1e-13 * energyRef) << "seed " << seed;
      EXPECT_LE((fStaged - fRef).lpNorm<Eigen::Infinity>(), 1e-13 * fRef.lpNorm<Eigen::Infinity>())
          << "seed " << seed;
      EXPECT_GT(fRef.lpNorm<Eigen::Infinity>(), 0.0);
    }
  }
}
