#pragma once
// The tank's prescribed motion applied to the fluid's wall and dummy particles in the inertial
// frame (the kinematics theta(t), its ramp and its derivatives: common/tank_motion.hpp): gravity
// stays vertical and the walls move, x = pivot + R(theta) (x_ref + d_ext - pivot),
// v = theta' e_z x (x - pivot) + R v_ext, where d_ext, v_ext are the (zero for rigid walls)
// externally prescribed structural motion in the tank frame (the coupling hook of particles.hpp).
// Positions are evaluated exactly at each time (no integration drift).

#include "common/case.hpp"
#include "common/tank_motion.hpp"
#include "fluid/particles.hpp"

namespace fsi::fluid {

class TankMotion : public TankKinematics {
public:
  using TankKinematics::TankKinematics;

  /// Sets x, v of every wall/dummy particle for time t.
  void apply(Particles& P, double t) const;
};

}  // namespace fsi::fluid
