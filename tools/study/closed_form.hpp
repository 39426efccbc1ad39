#pragma once
// The closed-form reference of one study case, from the scene's `[reference]`:
//   closed_form = "timoshenko_cantilever"  computed from the case's own data (its EI, GA_s, EA,
//                                           length and loads), where the case is such a beam;
//   closed_form = "euler_bernoulli_cantilever"  the same without shear deformation (GA_s -> oo),
//                                           e.g. the paper's w_ex = pL^4/(8EI) of Fig. 6;
//   literal values ("BEAM.end.v" = ...)     valid only for the physical data they were written
//                                           for: the scene file's, without any --set or --vary.
// Where a closed form does not apply, `setting` names the case's setting that makes it so.
#include <map>
#include <string>
#include <vector>

#include "engine/model_spec.hpp"
#include "tools/common/input_error.hpp"
#include "tools/scene/scene_loader.hpp"
#include "tools/study/metric.hpp"
#include "tools/study/study_plan.hpp"

namespace efgsim {

struct ClosedForm {
  std::map<std::string, double> values;  // metric text -> value
  std::string source;                    // the formula (and the data it was evaluated with)
  std::string setting;                   // does not apply: the setting (a scene key path)
  std::string why;                       // does not apply: why
  bool applies() const { return why.empty(); }
};

// The linear Timoshenko cantilever: one straight beam clamped (u, v, phi) at its start, a
// uniform distributed force q and point forces and moments at its free end, linear statics.
// With e the axis, n = e rotated by +90 degrees, p = q.n, q_a = q.e, P = F.n, F_a = F.e and M
// the end moment (counter-clockwise), integrating Q' = -p, M_b' = -Q, EI phi' = M_b,
// GA_s (v' - phi) = Q, EA u' = N, N' = -q_a from the free end:
//   phi(L) = (p L^3 / 6 + P L^2 / 2 + M L) / EI
//   v(L)   = (p L^4 / 8 + P L^3 / 3 + M L^2 / 2) / EI + (p L^2 / 2 + P L) / GA_s
//   u_a(L) = (q_a L^2 / 2 + F_a L) / EA
// and BEAM.end.u, .v are the global components of u_a e + v n, BEAM.end.phi = phi(L).
ClosedForm timoshenkoCantilever(const ModelSpec& spec);
// Its shear-rigid limit GA_s -> oo (Euler-Bernoulli): v(L) without the (pL^2/2 + PL)/GA_s term.
ClosedForm eulerBernoulliCantilever(const ModelSpec& spec);

// The reference of a case whose scene is `scene`; `file` is the scene as written (no
// overrides), for literal values. Without a [reference], why says so.
ClosedForm closedFormOf(const Scene& scene, const Scene& file);

// The closed-form reference of every case of a study, each from the case's own scene, or why
// there is none: the first case where it does not hold (naming the setting), or the first
// metric it has no value for (an rms: metric never has one).
struct ClosedReference {
  std::vector<std::vector<double>> values;  // [case][metric]
  std::string source, why;
  bool inScene = false;  // the scene has a [reference]
  bool applies() const { return why.empty(); }
};
ClosedReference closedReference(const StudyPlan& plan, const std::vector<Metric>& metrics);

// The error of --reference closed where r does not apply (exit status 2).
InputError closedRefused(const ClosedReference& r);

}  // namespace efgsim
