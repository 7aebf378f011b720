#include "common/tank_motion.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "common/error.hpp"

namespace fsi {

TankKinematics::TankKinematics(const MotionParams& m) {
  if (m.kind == "none") return;
  FSI_CHECK(m.kind == "roll", "motion.kind: unknown motion '" << m.kind << "'. Valid choices are: none, roll");
  FSI_CHECK(m.ramp_s >= 0.0, "motion.ramp must be >= 0, got " << m.ramp_s);
  FSI_CHECK(m.duration_s == 0.0 || m.duration_s >= 2.0 * m.ramp_s,
            "motion.duration must be 0 (forever) or at least 2 * motion.ramp = " << 2.0 * m.ramp_s << " s, got "
                                                                                << m.duration_s);
  active_ = true;
  duration_ = m.duration_s;
  amp_ = m.amplitude_deg * M_PI / 180.0;
  omega_ = m.omega_rad_s;
  ramp_ = m.ramp_s;
  pivot_ = m.pivot;
}

void TankKinematics::envelope(double t, double& f, double& df, double& ddf) const {
  f = 1.0;
  df = ddf = 0.0;
  if (duration_ > 0.0 && t >= duration_) {
    f = 0.0;
    return;
  }
  if (ramp_ <= 0.0) return;
  // Ramp up over [0, ramp], mirrored ramp down over [D - ramp, D]: f = 0.5 (1 - cos(pi s / ramp))
  // with s the time since the start (up) or until the end (down).
  double s = 0.0, sign = 1.0;
  if (t < ramp_)
    s = t;
  else if (duration_ > 0.0 && t > duration_ - ramp_)
    s = duration_ - t, sign = -1.0;
  else
    return;
  const double k = M_PI / ramp_;
  f = 0.5 * (1.0 - std::cos(k * s));
  df = sign * 0.5 * k * std::sin(k * s);
  ddf = 0.5 * k * k * std::cos(k * s);
}

double TankKinematics::angle(double t) const {
  if (!active_) return 0.0;
  double f, df, ddf;
  envelope(t, f, df, ddf);
  return f * amp_ * std::sin(omega_ * t);
}

double TankKinematics::rate(double t) const {
  if (!active_) return 0.0;
  double f, df, ddf;
  envelope(t, f, df, ddf);
  return amp_ * (df * std::sin(omega_ * t) + f * omega_ * std::cos(omega_ * t));
}

double TankKinematics::acceleration(double t) const {
  if (!active_) return 0.0;
  double f, df, ddf;
  envelope(t, f, df, ddf);
  const double s = std::sin(omega_ * t), c = std::cos(omega_ * t);
  return amp_ * (ddf * s + 2.0 * df * omega_ * c - f * omega_ * omega_ * s);
}

Vec2 TankKinematics::to_inertial(const Vec2& tank, double t) const {
  if (!active_) return tank;
  return pivot_ + Eigen::Rotation2Dd(angle(t)) * (tank - pivot_);
}

Vec2 TankKinematics::to_tank(const Vec2& inertial, double t) const {
  if (!active_) return inertial;
  return pivot_ + Eigen::Rotation2Dd(-angle(t)) * (inertial - pivot_);
}

}  // namespace fsi
