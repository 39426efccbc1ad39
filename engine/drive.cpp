#include "engine/drive.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/model.hpp"
#include "engine/parameter_classes.hpp"
#include "engine/pin_joint.hpp"

namespace efgsim {
namespace {

const char* kComponent[3] = {"u", "v", "phi"};

DriveProfile profileOf(const DriveSpec& d) {
  try {
    if (d.hasTable) return DriveProfile::table(d.tableT, d.tableValue);
    return DriveProfile::ramp(d.rate, d.rampTime);
  } catch (const std::invalid_argument& e) {
    throw ModelError(d.key + (d.hasTable         ? ".table"
                              : d.rampTime < 0.0 ? ".ramp_time"
                                                 : ".rate"),
                     e.what());
  }
}

}  // namespace

void addDrives(Model& m, const ModelSpec& spec, const ParameterClasses& classes) {
  for (const DriveSpec& ds : spec.drives) {  // beam and point in [0, L]: Model::build
    if (ds.component < 0 || ds.component > 2)
      throw ModelError(ds.key + ".component", "must be \"u\", \"v\" or \"phi\"");
    Drive d;
    d.name = ds.name;
    d.key = ds.key;
    d.beam = ds.beam;
    d.at = ds.at;
    d.component = ds.component;
    d.full = pointParameter(m, ds.beam, ds.at, ds.key, "a drive") + ds.component;
    if (classes.fixed(d.full))
      throw ModelError(ds.key + ".component",
                       std::string("a drive on a fixed component: ") + kComponent[ds.component] +
                           " of this point is fixed by a support (or tied to a fixed one)");
    d.profile = profileOf(ds);
    m.drives.push_back(std::move(d));
  }
}

void numberDrives(Model& m) {
  for (std::size_t k = 0; k < m.drives.size(); ++k) {
    Drive& d = m.drives[k];
    if (m.freeIndex[d.full] == -2)
      throw ModelError(d.key + ".at", "the point is a translational joint's slider point");
    d.coordinate = m.freeIndex[d.full];
    d.weight = m.freeScale[d.full];
    for (std::size_t j = 0; j < k; ++j)
      if (m.drives[j].coordinate == d.coordinate)
        throw ModelError(d.key, "redundant: drive '" + m.drives[j].name +
                                    "' already prescribes this component (directly or through a "
                                    "pin, weld or roller)");
    // A translational joint's mass update (J6, J7) couples every parameter of its rail and
    // slider beams; a drive there would need its rows taken out of that update.
    for (const Joint& j : m.joints)
      for (int beam : {j.rail, j.slider}) {
        const Beam& b = m.beams[beam];
        for (int i = b.offset; i < b.offset + b.params(); ++i)
          if (m.freeIndex[i] == d.coordinate)
            throw ModelError(d.key + ".beam", "a drive that moves beam '" + b.name +
                                                  "' of translational joint '" + j.name +
                                                  "' is not built yet");
      }
  }
}

void startDrives(const Model& m, Eigen::VectorXd& qdot) {
  for (const Drive& d : m.drives) {
    const double rate = d.profile.rate(0.0);
    if (m.initial.given && !m.initial.isStatic) {  // a rigid motion
      const double field = d.weight * qdot[d.coordinate];
      if (std::abs(field - rate) > 1e-12 * std::max({std::abs(field), std::abs(rate), 1e-300}))
        throw ModelError(d.key, "the [initial] motion gives " +
                                    std::string(kComponent[d.component]) + " a rate of " +
                                    std::to_string(field) +
                                    " at the drive's point, but the drive "
                                    "starts at " +
                                    std::to_string(rate));
    }
    qdot[d.coordinate] = rate / d.weight;
  }
}

}  // namespace efgsim
