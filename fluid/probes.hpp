#pragma once
// Pressure probes: the mean pressure of the wall-layer particles whose tank-frame reference
// position lies within `radius` of the probe position (tank frame, so the probe moves with the
// roll; radius 0 in the case file -> 2 l0). Sampled after every fluid step; the series
// (time [s], pressure [Pa]) are what the results writer puts in /probes/<name>/{time,pressure}.

#include <string>
#include <vector>

#include "common/case.hpp"
#include "fluid/particles.hpp"

namespace fsi::fluid {

class PressureProbe {
public:
  /// Finds the member wall particles; throws fsi::Error naming the probe if there are none.
  PressureProbe(const ProbeSpec& spec, const Particles& P, double l0_m);

  const std::string& name() const { return name_; }
  const Vec2& position() const { return position_; }
  double radius() const { return radius_; }
  const std::vector<int>& members() const { return members_; }
  double sample(const Particles& P) const;  ///< mean pressure [Pa]

private:
  std::string name_;
  Vec2 position_;
  double radius_ = 0.0;
  std::vector<int> members_;
};

struct ProbeSeries {
  std::string name;
  std::vector<double> time;      ///< [s]
  std::vector<double> pressure;  ///< [Pa]
};

}  // namespace fsi::fluid
