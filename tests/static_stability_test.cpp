// The static solver reports the stability of the equilibrium it found (the negative pivots of
// the tangent on the admissible variations): past Euler's load Newton converges to the nearly
// straight, unstable branch of an imperfect column, and that must not pass silently.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <unistd.h>
#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "engine/static_solver.hpp"
#include "engine/static_stability.hpp"
#include "tests/child_process.hpp"
#include "tests/test_support.hpp"

using namespace efgsim;
namespace fs = std::filesystem;

namespace {

// A column along X clamped at x = 0: L = 1, EI = 1, EA = GA_s = 100, under the tip force
// (-P, 1e-5 P), P = f P_E, Euler's load P_E = pi^2 EI / (4 L^2). Default solver settings
// (10 load steps, so the last one steps over P_E from the straight state).
constexpr double kL = 1.0, kEI = 1.0, kEA = 100.0;
const double kEuler = std::numbers::pi * std::numbers::pi * kEI / (4.0 * kL * kL);

Model column(BoundaryMethod bm, double f, double imperfection = 1e-5, int nodes = 41) {
  ModelSpec spec;
  BeamSpec b = test::straightBeam("c", kL, 0.0, nodes, ShapeMethod::Efg, 2.5, {kEA, kEA, kEI});
  b.disc.boundary = bm;
  spec.beams.push_back(b);
  spec.supports.push_back({0, 0.0, {true, true, true}, "support.0", ""});
  LoadSpec load;
  load.at = kL;
  load.force = {-f * kEuler, imperfection * f * kEuler};
  spec.loads.push_back(load);
  spec.solver.linear = false;
  return Model::build(spec);
}

// The number of negative eigenvalues of the same tangent, found independently of the solver's
// LDL^T: dense K on the free parameters, restricted to an orthonormal basis of null(G) from an
// SVD (not the solver's elimination), by SelfAdjointEigenSolver. The reduced matrix is scaled
// to a unit diagonal first (a congruence, so the inertia is kept): the penalty entries
// (alpha ~ 6e11) would otherwise put the solver's absolute error eps |K| near the physical
// eigenvalues (~1e-3). Fails the test unless every eigenvalue is clear of that error, so that
// the count is unambiguous.
int eigenvalueCount(const Model& m, const Eigen::VectorXd& d) {
  const StaticTangent t = staticTangent(m, d);
  const Eigen::MatrixXd K = Eigen::MatrixXd(t.K), G = Eigen::MatrixXd(t.G);
  Eigen::MatrixXd Z = Eigen::MatrixXd::Identity(K.rows(), K.cols());
  if (G.rows() > 0) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeFullV);
    Z = svd.matrixV().rightCols(K.rows() - G.rows());
  }
  const Eigen::MatrixXd R = Z.transpose() * K * Z;
  const Eigen::VectorXd s = R.diagonal().cwiseAbs().cwiseSqrt().cwiseInverse();
  const Eigen::VectorXd lambda = test::symmetricEigenvalues(s.asDiagonal() * R * s.asDiagonal());
  EXPECT_GT(lambda.cwiseAbs().minCoeff(), 1e-10 * lambda.cwiseAbs().maxCoeff());
  return static_cast<int>((lambda.array() < 0.0).count());
}

constexpr BoundaryMethod kMethods[] = {BoundaryMethod::Modified, BoundaryMethod::Lagrange,
                                       BoundaryMethod::Penalty};

}  // namespace

// 1.02 P_E: the stable elastica has its tip at v = +0.25 L; Newton stays on the nearly straight
// branch (tip v about -4e-4), which has one falling direction (the first buckling mode).
TEST(StaticStability, PastEulersLoadTheStraightBranchHasOneNegativePivot) {
  for (BoundaryMethod bm : kMethods) {
    const Model m = column(bm, 1.02);
    const StaticResult r = solveStatic(m);
    ASSERT_TRUE(r.converged) << r.message;
    ASSERT_LT(std::abs(fieldAt(m.beams[0], r.d, kL)[1]), 1e-2) << "not the straight branch";
    EXPECT_EQ(r.negativePivots, 1) << int(bm);
    EXPECT_EQ(eigenvalueCount(m, r.d), 1) << int(bm);
  }
}

TEST(StaticStability, BelowEulersLoadTheEquilibriumIsStable) {
  for (BoundaryMethod bm : kMethods) {
    const Model m = column(bm, 0.98);
    const StaticResult r = solveStatic(m);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_EQ(r.negativePivots, 0) << int(bm);
    EXPECT_EQ(eigenvalueCount(m, r.d), 0) << int(bm);
  }
}

// A perfect column stays straight at any load; past the second buckling load (9 P_E for a
// rigid-shear column, lower with GA_s = 100) two directions fall. The count of more than one
// negative pivot agrees with the eigenvalues, for every boundary method.
TEST(StaticStability, NegativePivotsCountEveryFallingDirection) {
  for (BoundaryMethod bm : kMethods) {
    const Model m = column(bm, 12.0, 0.0);
    const StaticResult r = solveStatic(m);
    ASSERT_TRUE(r.converged) << r.message;
    EXPECT_GE(r.negativePivots, 2) << int(bm);
    EXPECT_EQ(r.negativePivots, eigenvalueCount(m, r.d)) << int(bm);
  }
}

// The null-space basis of dependent constraint rows: a repeated row adds no constraint.
TEST(StaticStability, NullSpaceBasisDropsDependentRows) {
  Eigen::SparseMatrix<double> G(3, 4);
  G.insert(0, 0) = 1.0;
  G.insert(0, 1) = 2.0;
  G.insert(1, 0) = 2.0;
  G.insert(1, 1) = 4.0;  // = 2 row 0
  G.insert(2, 3) = 1.0;
  const Eigen::SparseMatrix<double> Z = nullSpaceBasis(G, 4);
  ASSERT_EQ(Z.cols(), 2);
  EXPECT_LT((Eigen::MatrixXd(G) * Eigen::MatrixXd(Z)).norm(), 1e-15);
  EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(Eigen::MatrixXd(Z)).rank(), 2);
}

// `efgsim run` says so: summary.json has negative_pivots and stable, and stderr a warning; the
// run still succeeds (exit 0), since the equilibrium is a correct one.
TEST(StaticStability, RunReportsAnUnstableEquilibriumInSummaryAndOnStderr) {
  const fs::path dir = fs::temp_directory_path() / ("efgsim-stability-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (double f : {1.02, 0.98}) {
    {
      std::ofstream scene(dir / "column.toml");
      scene << fmt::format(
          "[solver]\nkind = \"static\"\nlinear = false\n[[beam]]\nname = \"c\"\n"
          "start = [0.0, 0.0]\nend = [1.0, 0.0]\nEA = 100.0\nGA = 100.0\nEI = 1.0\n"
          "[beam.discretization]\nnodes = 41\nsupport = 0.0625\n[[support]]\nbeam = \"c\"\n"
          "at = \"start\"\nfix = [\"u\", \"v\", \"phi\"]\n[[load]]\nbeam = \"c\"\n"
          "at = \"end\"\nforce = [{}, {}]\n",
          -f * kEuler, 1e-5 * f * kEuler);
    }
    const test::Child c = test::start(
        {EFGSIM_BINARY, "run", (dir / "column.toml").string(), "--out", (dir / "out").string()},
        dir / "log");
    const test::Ended e = test::wait(c);
    ASSERT_TRUE(e.exited && e.status == 0) << e.output;
    std::ifstream in(dir / "out" / "summary.json");
    const auto j = nlohmann::json::parse(in);
    const bool unstable = f > 1.0;
    EXPECT_EQ(j["negative_pivots"], unstable ? 1 : 0) << f;
    EXPECT_EQ(j["stable"], !unstable) << f;
    EXPECT_EQ(j["stability_matrix"], "tangent stiffness on the free parameters");
    EXPECT_EQ(e.output.find("warning: the equilibrium found is unstable") != std::string::npos,
              unstable)
        << e.output;
  }
  fs::remove_all(dir);
}
