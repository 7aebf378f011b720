#include "fluid/motion.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "common/error.hpp"

namespace fsi::fluid {

TankMotion::TankMotion(const MotionParams& m) {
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

void TankMotion::envelope(double t, double& f, double& df) const {
  f = 1.0;
  df = 0.0;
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
  f = 0.5 * (1.0 - std::cos(M_PI * s / ramp_));
  df = sign * 0.5 * M_PI / ramp_ * std::sin(M_PI * s / ramp_);
}

double TankMotion::angle(double t) const {
  if (!active_) return 0.0;
  double f, df;
  envelope(t, f, df);
  return f * amp_ * std::sin(omega_ * t);
}

double TankMotion::rate(double t) const {
  if (!active_) return 0.0;
  double f, df;
  envelope(t, f, df);
  return amp_ * (df * std::sin(omega_ * t) + f * omega_ * std::cos(omega_ * t));
}

Vec2 TankMotion::to_inertial(const Vec2& tank, double t) const {
  if (!active_) return tank;
  return pivot_ + Eigen::Rotation2Dd(angle(t)) * (tank - pivot_);
}

Vec2 TankMotion::to_tank(const Vec2& inertial, double t) const {
  if (!active_) return inertial;
  return pivot_ + Eigen::Rotation2Dd(-angle(t)) * (inertial - pivot_);
}

void TankMotion::apply(Particles& P, double t) const {
  const double th = angle(t), w = rate(t);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(th).toRotationMatrix();
  const int n = P.size();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (P.kind[i] == Kind::Fluid) continue;
    const Vec2 rel = R * (P.x_ref[i] + P.d_ext[i] - pivot_);
    P.x[i] = pivot_ + rel;
    P.v[i] = w * Vec2(-rel.y(), rel.x()) + R * P.v_ext[i];
  }
}

}  // namespace fsi::fluid
