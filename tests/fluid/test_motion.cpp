// Roll kinematics: theta(t), wall velocity = omega x r (matches finite differences of the
// positions), tank/inertial transforms inverse of each other.
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.hpp"
#include "fluid/motion.hpp"

using namespace fsi::fluid;

namespace {
/// Roll of amplitude [deg] at omega [rad/s] about the origin, with optional ramp and duration [s].
fsi::MotionParams roll(double amplitude_deg, double omega, double ramp = 0.0, double duration = 0.0) {
  fsi::MotionParams m;
  m.kind = "roll";
  m.amplitude_deg = amplitude_deg;
  m.omega_rad_s = omega;
  m.ramp_s = ramp;
  m.duration_s = duration;
  return m;
}
}  // namespace

TEST(Motion, RollKinematics) {
  fsi::MotionParams m = roll(4.0, 5.38);
  m.pivot = {0.45, 0.0};
  const TankMotion tm(m);
  const double A = 4.0 * M_PI / 180.0;
  EXPECT_NEAR(tm.angle(0.3), A * std::sin(5.38 * 0.3), 1e-15);
  Particles P;
  const int i = P.add(Kind::Wall, Vec2(0.0, 0.508));
  const double t = 0.41, h = 1e-6;
  tm.apply(P, t + h);
  const Vec2 xp = P.x[i];
  tm.apply(P, t - h);
  const Vec2 xm = P.x[i];
  tm.apply(P, t);
  EXPECT_LT((P.v[i] - (xp - xm) / (2 * h)).norm(), 1e-7);
  EXPECT_LT((tm.to_tank(P.x[i], t) - Vec2(0.0, 0.508)).norm(), 1e-14);
  EXPECT_NEAR((P.x[i] - m.pivot).norm(), (Vec2(0.0, 0.508) - m.pivot).norm(), 1e-14);
  // theta > 0 is counter-clockwise: the left roof corner moves down-left when theta grows.
  EXPECT_NEAR(tm.rate(0.0), A * 5.38, 1e-14);
}

TEST(Motion, RampStartsAtRest) {
  const TankMotion tm(roll(4.0, 5.38, 1.0));
  EXPECT_NEAR(tm.rate(0.0), 0.0, 1e-15);
  EXPECT_NEAR(tm.angle(2.0), 4.0 * M_PI / 180.0 * std::sin(5.38 * 2.0), 1e-15);
}

// motion.duration: the mirrored ramp brings the tank to rest at D (angle and rate 0 there and
// after), and the rate is the derivative of the angle inside the ramp-down (central difference,
// O(h^2) ~ 1e-9 relative here).
TEST(Motion, DurationRampsDownToRest) {
  fsi::MotionParams m = roll(2.0, 5.38, 0.5, 1.2);
  const TankMotion tm(m);
  EXPECT_NEAR(tm.angle(1.2 - 1e-9), 0.0, 1e-12);
  EXPECT_NEAR(tm.rate(1.2 - 1e-9), 0.0, 1e-9);
  EXPECT_EQ(tm.angle(1.5), 0.0);
  EXPECT_EQ(tm.rate(1.5), 0.0);
  const double h = 1e-6;
  for (double t : {0.75, 0.9, 1.1}) {
    const double fd = (tm.angle(t + h) - tm.angle(t - h)) / (2 * h);
    EXPECT_NEAR(tm.rate(t), fd, 1e-6 * std::abs(fd) + 1e-9) << "t = " << t;
  }
  m.duration_s = 0.8;  // shorter than two ramps
  EXPECT_THROW(TankMotion{m}, fsi::Error);
}

TEST(Motion, ExternalHookComposesWithRoll) {
  const TankMotion tm(roll(10.0, 1.0));
  Particles P;
  const int i = P.add(Kind::Wall, Vec2(1.0, 0.0));
  P.d_ext[i] = Vec2(0.0, 0.01);
  P.v_ext[i] = Vec2(0.0, 0.2);
  const double t = 0.7;
  tm.apply(P, t);
  EXPECT_LT((tm.to_tank(P.x[i], t) - Vec2(1.0, 0.01)).norm(), 1e-14);
  const double th = tm.angle(t);
  const Vec2 expect = tm.rate(t) * Vec2(-P.x[i].y(), P.x[i].x()) + 0.2 * Vec2(-std::sin(th), std::cos(th));
  EXPECT_LT((P.v[i] - expect).norm(), 1e-14);
}

TEST(Motion, UnknownKind) {
  fsi::MotionParams m;
  m.kind = "heave";
  EXPECT_THROW(TankMotion{m}, fsi::Error);
}

// The angular acceleration (common/tank_motion.hpp, used for the beams' Euler loads) is the
// derivative of the rate: in the ramp up, in the steady part and in the ramp down (central
// difference, O(h^2) ~ 1e-8 relative here), and A omega^2 sin at a steady-state extreme.
TEST(Motion, AccelerationIsTheRateDerivative) {
  const TankMotion tm(roll(4.0, 5.38, 0.5, 3.0));
  const double h = 1e-5;
  for (double t : {0.1, 0.3, 0.49, 1.0, 1.7, 2.6, 2.9}) {
    const double fd = (tm.rate(t + h) - tm.rate(t - h)) / (2 * h);
    EXPECT_NEAR(tm.acceleration(t), fd, 1e-7 * std::abs(fd) + 1e-8) << "t = " << t;
  }
  const TankMotion steady(roll(4.0, 5.38));
  const double t = M_PI / 2 / 5.38;
  EXPECT_NEAR(steady.acceleration(t), -4.0 * M_PI / 180.0 * 5.38 * 5.38, 1e-12);
  EXPECT_EQ(TankMotion().acceleration(1.0), 0.0);
}
