#include "engine/beam.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/fem_shape.hpp"
#include "engine/mls_shape.hpp"
#include "engine/modified_shape.hpp"
#include "engine/number_text.hpp"

namespace efgsim {
namespace {

std::string fmtNum(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Nodes or cell boundaries must be increasing, start at 0 and end at L.
void checkCover(const std::vector<double>& v, double L, const std::string& key, const char* what) {
  if (v.size() < 2) throw ModelError(key, std::string("needs at least 2 ") + what);
  for (double x : v)
    if (!std::isfinite(x)) throw ModelError(key, std::string(what) + " must be finite");
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      throw ModelError(key, std::string(what) + " must be strictly increasing (entry " +
                                std::to_string(i) + ")");
  const double tol = 1e-9 * L;
  if (std::abs(v.front()) > tol || std::abs(v.back() - L) > tol)
    throw ModelError(key, std::string(what) + " must cover the beam from 0 to L = " + fmtNum(L) +
                              " (they span " + fmtNum(v.front()) + " .. " + fmtNum(v.back()) + ")");
}

void checkPositive(double v, const std::string& key, const char* what) {
  if (!std::isfinite(v) || !(v > 0.0))
    throw ModelError(key, std::string(what) + " must be positive and finite, got " + fmtNum(v));
}

// Geometry, section and densities: the one check of them (the loader locates its errors).
Beam beamGeometry(const BeamSpec& spec, const std::string& k) {
  Beam b;
  b.name = spec.name;
  b.start = spec.start;
  const Eigen::Vector2d axis = spec.end - spec.start;
  if (!spec.start.allFinite() || !spec.end.allFinite())
    throw ModelError(k + ".end", "start and end must be finite");
  b.length = std::hypot(axis.x(), axis.y());
  if (!(b.length > 0.0)) throw ModelError(k + ".end", "start and end coincide: zero length");
  if (!std::isfinite(b.length)) throw ModelError(k + ".end", "the beam's length is not finite");
  b.phi0 = std::atan2(axis.y(), axis.x());
  b.cos0 = std::cos(b.phi0);
  b.sin0 = std::sin(b.phi0);
  checkPositive(spec.section.EA, k + ".EA", "stretch rigidity EA");
  checkPositive(spec.section.GA, k + ".GA", "shear rigidity GA");
  checkPositive(spec.section.EI, k + ".EI", "bending rigidity EI");
  if (!std::isfinite(spec.rhoA) || spec.rhoA < 0.0)
    throw ModelError(k + ".rhoA", "rhoA must be finite and not negative");
  if (!std::isfinite(spec.rhoI) || spec.rhoI < 0.0)
    throw ModelError(k + ".rhoI", "rhoI must be finite and not negative");
  b.section = spec.section;
  b.rhoA = spec.rhoA;
  b.rhoI = spec.rhoI;
  return b;
}

// The shape provider of the discretization (FEM; MLS, modified at the physical points), and
// the Gauss rule of the axial and shear terms.
int buildShape(Beam& b, const BeamSpec& spec, const std::vector<double>& nodes,
               std::vector<double>& cells, const std::vector<double>& physicalPoints,
               const std::string& kd) {
  const DiscretizationSpec& d = spec.disc;
  int reduced = d.reducedGauss;
  if (d.method == ShapeMethod::Fem) {
    cells = nodes;  // FEM integrates element by element
    if (d.boundary != BoundaryMethod::Modified)
      throw ModelError(kd + ".boundary",
                       "FEM nodal values are physical: use boundary = \"modified\"");
    for (double x : physicalPoints) {
      const bool onNode = std::any_of(nodes.begin(), nodes.end(), [&](double n) {
        return std::abs(n - x) <= 1e-12 * b.length;
      });
      if (!onNode)
        throw ModelError(kd + ".nodes",
                         "FEM needs a node at x = " + fmtNum(x) + " where a support or joint acts");
    }
    b.shape = std::make_shared<FemShape>(nodes);
    if (reduced == 0) reduced = 1;
  } else {
    checkPositive(d.support, kd + ".support", "support radius r");
    if (auto x = MlsShape::singularPoint(nodes, d.support)) {
      double h = 0.0;
      for (std::size_t i = 1; i < nodes.size(); ++i) h = std::max(h, nodes[i] - nodes[i - 1]);
      throw ModelError(kd + ".support", "beam '" + spec.name + "': support radius r = " +
                                            fmtNum(d.support) + " <= node spacing " + fmtNum(h) +
                                            "; A(x) is singular at x = " + fmtNum(*x) +
                                            " (fewer than 2 nodes inside the support)");
    }
    // Beyond a few beam lengths the weights are flat to round-off and MLS degenerates to one
    // global linear fit: the beam could no longer bend.
    if (d.support > kMaxSupportRatio * b.length)
      throw ModelError(kd + ".support", "support radius r = " + fmtNum(d.support) + " exceeds " +
                                            fmtNum(kMaxSupportRatio) +
                                            " L = " + fmtNum(kMaxSupportRatio * b.length) +
                                            "; the MLS weights become flat and the approximation "
                                            "degenerates to a single linear fit");
    auto mls = std::make_shared<MlsShape>(nodes, d.support);
    if (d.boundary == BoundaryMethod::Modified) {
      std::vector<PhysicalPoint> pts{{0, 0.0}, {mls->nodeCount() - 1, b.length}};
      try {
        for (double x : physicalPoints) ModifiedShape::addPoint(*mls, pts, x);
        b.shape = std::make_shared<ModifiedShape>(mls, pts);
      } catch (const std::invalid_argument& e) {
        throw ModelError(kd + ".nodes", std::string(e.what()) +
                                            " (supports and joints need physical values at "
                                            "distinct points, one node each)");
      }
    } else {
      b.shape = mls;
    }
    if (reduced == 0) reduced = d.gauss;
  }
  return reduced;
}

// The tables of N, N' at the Gauss points, refused before they are allocated if too large.
void buildTables(Beam& b, const DiscretizationSpec& d, const std::vector<double>& nodes,
                 const std::vector<double>& cells, int reduced, const std::string& kd) {
  // Memory of the tabulated shape functions and of a tangent assembly, refused before it is
  // allocated: points x (nonzero functions per point)^2 x 9 entries.
  const double points = static_cast<double>(cells.size() - 1) * std::max(d.gauss, reduced);
  const double perPoint =
      static_cast<double>(std::min<std::size_t>(b.shape->maxSupport(), nodes.size()));
  if (points * perPoint * perPoint * 9.0 > kMaxTangentEntries)
    throw ModelError(kd + ".cells", "too large: " + fmtNum(points) + " Gauss points with up to " +
                                        fmtNum(perPoint) + " nodes each need " +
                                        fmtNum(points * perPoint * perPoint * 9.0 * 16.0 / 1e9) +
                                        " GB for the stiffness; reduce cells, gauss or support");
  b.bending = std::make_shared<ShapeTable>(ShapeTable::build(*b.shape, cells, d.gauss));
  // Every node must be seen by some Gauss point, or its parameters have no stiffness or mass.
  {
    std::vector<char> seen(nodes.size(), 0);
    for (int i : b.bending->index) seen[i] = 1;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (!seen[i])
        throw ModelError(kd + ".cells", "node " + std::to_string(i) +
                                            " at x = " + roundTrip(nodes[i]) +
                                            " has no Gauss point inside its support; use more "
                                            "cells or a larger support radius");
  }
  b.membrane = reduced == d.gauss
                   ? b.bending
                   : std::make_shared<ShapeTable>(ShapeTable::build(*b.shape, cells, reduced));
}

}  // namespace

Beam buildBeam(const BeamSpec& spec, const std::vector<double>& physicalPoints) {
  const std::string k = "beam." + spec.name;
  const std::string kd = k + ".discretization";
  Beam b = beamGeometry(spec, k);
  const DiscretizationSpec& d = spec.disc;
  checkCover(d.nodes, b.length, kd + ".nodes", "nodes");
  std::vector<double> nodes = d.nodes;
  nodes.front() = 0.0;
  nodes.back() = b.length;
  std::vector<double> cells = d.cells.empty() ? nodes : d.cells;
  checkCover(cells, b.length, kd + ".cells", "cell boundaries");
  cells.front() = 0.0;
  cells.back() = b.length;
  if (d.gauss < 1 || d.gauss > 7) throw ModelError(kd + ".gauss", "gauss must be 1 to 7");
  if (d.reducedGauss < 0 || d.reducedGauss > 7)
    throw ModelError(kd + ".reduced_gauss", "reduced_gauss must be 1 to 7");
  for (double x : physicalPoints)
    if (!(x >= 0.0 && x <= b.length))
      throw ModelError(k, "a point at x = " + fmtNum(x) + " lies outside the beam [0, " +
                              fmtNum(b.length) + "]");

  const int reduced = buildShape(b, spec, nodes, cells, physicalPoints, kd);
  b.boundary = d.boundary;
  if (!std::isfinite(d.penalty) || d.penalty < 0.0)
    throw ModelError(kd + ".penalty", "penalty must be finite and not negative");
  // Default penalty: 1e7 times the largest stiffness per length of a node spacing, so that the
  // constraint is met to about 1e-7 of the free motion while the system stays well conditioned.
  const double h = b.length / static_cast<double>(nodes.size() - 1);
  const double scale = std::max({b.section.EA, b.section.GA, b.section.EI / (h * h)}) / h;
  b.penalty = d.penalty > 0.0 ? d.penalty : 1e7 * scale;

  buildTables(b, d, nodes, cells, reduced, kd);
  return b;
}

int Beam::physicalNode(double x) const {
  for (int i = 0; i < nodes(); ++i) {
    const auto p = shape->physicalPoint(i);
    if (p && std::abs(*p - x) <= 1e-12 * length) return i;
  }
  return -1;
}

Eigen::Vector3d fieldAt(const Beam& beam, const Eigen::Ref<const Eigen::VectorXd>& full, double x) {
  ShapeEval e;
  e.reserve(beam.shape->evaluationCapacity());
  beam.shape->evaluate(x, e);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < e.size(); ++k)
    out += e.N[k] * full.segment<3>(beam.offset + 3 * e.index[k]);
  return out;
}

Strains strainsAt(const Beam& beam, const Eigen::Ref<const Eigen::VectorXd>& full, double x) {
  ShapeEval e;
  e.reserve(beam.shape->evaluationCapacity());
  beam.shape->evaluate(x, e);
  // a = B d at x, as at a Gauss point in integrateStrain.
  LocalVars a = LocalVars::Zero();
  for (std::size_t k = 0; k < e.size(); ++k) {
    const Eigen::Vector3d p = full.segment<3>(beam.offset + 3 * e.index[k]);
    a[0] += e.dN[k] * p[0];
    a[1] += e.dN[k] * p[1];
    a[2] += e.N[k] * p[2];
    a[3] += e.dN[k] * p[2];
  }
  return reissnerStrains(beam.phi0, a);
}

}  // namespace efgsim
