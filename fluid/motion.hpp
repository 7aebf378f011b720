#pragma once
// Prescribed tank kinematics (motion.kind = "roll"): theta(t) = f(t) A sin(omega t) about the
// pivot, f a smooth ramp 0.5 (1 - cos(pi t / ramp)) for t < ramp (1 after; ramp = motion.ramp);
// with motion.duration = D > 0 the mirror ramp 0.5 (1 - cos(pi (D - t) / ramp)) brings it to rest
// over [D - ramp, D] and f = 0 after (a smooth excitation followed by free motion).
// Applied to wall and dummy particles in the inertial frame: gravity stays vertical and the
// walls move, x = pivot + R(theta) (x_ref + d_ext - pivot), v = theta' e_z x (x - pivot) + R v_ext,
// where d_ext, v_ext are the (zero for rigid walls) externally prescribed structural motion in
// the tank frame (the coupling hook of particles.hpp). Positions are evaluated exactly at each
// time (no integration drift). theta > 0 is counter-clockwise.

#include "common/case.hpp"
#include "fluid/particles.hpp"

namespace fsi::fluid {

class TankMotion {
public:
  TankMotion() = default;
  /// Throws fsi::Error for an unknown motion.kind (valid: none, roll).
  explicit TankMotion(const MotionParams& m);

  bool active() const { return active_; }
  double angle(double t) const;  ///< theta(t) [rad]
  double rate(double t) const;   ///< theta'(t) [rad/s]
  Vec2 pivot() const { return pivot_; }

  Vec2 to_inertial(const Vec2& tank, double t) const;
  Vec2 to_tank(const Vec2& inertial, double t) const;

  /// Sets x, v of every wall/dummy particle for time t.
  void apply(Particles& P, double t) const;

private:
  bool active_ = false;
  void envelope(double t, double& f, double& df) const;
  double amp_ = 0.0, omega_ = 0.0, ramp_ = 0.0, duration_ = 0.0;
  Vec2 pivot_ = Vec2::Zero();
};

}  // namespace fsi::fluid
