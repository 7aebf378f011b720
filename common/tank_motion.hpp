#pragma once
// Prescribed tank kinematics (motion.kind = "roll"), shared by the fluid (which moves its wall
// particles in the inertial frame, fluid/motion.hpp) and the structure (which is solved in the
// tank frame and feels the motion as loads, structure/frame_model.hpp motion_loads).
//   theta(t) = f(t) A sin(omega t) about the pivot, f a smooth ramp 0.5 (1 - cos(pi t / ramp))
// for t < ramp (1 after; ramp = motion.ramp); with motion.duration = D > 0 the mirror ramp
// 0.5 (1 - cos(pi (D - t) / ramp)) brings it to rest over [D - ramp, D] and f = 0 after (a smooth
// excitation followed by free motion). theta > 0 is counter-clockwise; rate and acceleration are
// the exact derivatives.

#include "common/case.hpp"

namespace fsi {

class TankKinematics {
public:
  TankKinematics() = default;
  /// Throws fsi::Error for an unknown motion.kind (valid: none, roll) or a bad ramp/duration.
  explicit TankKinematics(const MotionParams& m);

  bool active() const { return active_; }
  double angle(double t) const;         ///< theta(t) [rad]
  double rate(double t) const;          ///< theta'(t) [rad/s]
  double acceleration(double t) const;  ///< theta''(t) [rad/s^2]
  Vec2 pivot() const { return pivot_; }

  Vec2 to_inertial(const Vec2& tank, double t) const;
  Vec2 to_tank(const Vec2& inertial, double t) const;

private:
  /// f, f', f'' of the ramp envelope at t.
  void envelope(double t, double& f, double& df, double& ddf) const;
  bool active_ = false;
  double amp_ = 0.0, omega_ = 0.0, ramp_ = 0.0, duration_ = 0.0;
  Vec2 pivot_ = Vec2::Zero();
};

}  // namespace fsi
