#include "fluid/probes.hpp"

#include "common/error.hpp"

namespace fsi::fluid {

PressureProbe::PressureProbe(const ProbeSpec& spec, const Particles& P, double l0_m) : name_(spec.name) {
  FSI_CHECK(spec.kind == "pressure", "probe '" << spec.name << "': the fluid samples pressure probes only");
  FSI_CHECK(spec.position.has_value(), "probe '" << spec.name << "': a pressure probe needs a position");
  position_ = *spec.position;
  radius_ = spec.radius_m > 0.0 ? spec.radius_m : 2.0 * l0_m;
  for (int i = 0; i < P.size(); ++i)
    if (P.kind[i] == Kind::Wall && (P.x_ref[i] - position_).norm() < radius_) members_.push_back(i);
  FSI_CHECK(!members_.empty(), "probe '" << spec.name << "' at (" << position_.x() << ", " << position_.y()
                                         << ") m: no wall particle within radius " << radius_
                                         << " m; put the probe on a wall or enlarge probe.radius");
}

double PressureProbe::sample(const Particles& P) const {
  double s = 0.0;
  for (int i : members_) s += P.p[i];
  return s / static_cast<double>(members_.size());
}

}  // namespace fsi::fluid
