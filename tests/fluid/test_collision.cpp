// Collision model (fluid/collision.hpp): the walls' work in the collisions.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "fluid/collision.hpp"

using namespace fsi::fluid;
using Vec2 = Eigen::Vector2d;

namespace {
double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

// One fluid particle running into one moving wall particle: the impulse per unit mass is
// dv = (1 + c) v_n e (v_n = (v_j - v_i) . e < 0), and the wall does the work dv . v_j; the
// elastic part is dv . R v_ext_j. Hand-computed values, to round-off.
TEST(Collision, WallWorkOfOneImpulse) {
  Particles P;
  const int i = P.add(Kind::Fluid, Vec2(0.0, 0.0));
  const int j = P.add(Kind::Wall, Vec2(0.006, 0.0));
  P.v[i] = Vec2(1.0, 0.3);
  P.v[j] = Vec2(-0.5, 0.2);
  P.v_ext[j] = Vec2(0.1, 0.05);
  NeighborList nl;
  nl.build(P.x, std::vector<std::uint8_t>{1, 1}, 0.02);
  const CollisionParams cp{0.2, 0.008};
  CollisionWallWork w;
  w.R = Eigen::Rotation2Dd(0.3).toRotationMatrix();
  std::vector<Vec2> dv;
  EXPECT_EQ(apply_collisions(P, nl, cp, 1e-4, dv, &w), 1);
  const Vec2 imp(1.2 * (-0.5 - 1.0), 0.0);  // (1 + c) v_n e, e = (1, 0)
  EXPECT_NEAR((P.v[i] - Vec2(1.0, 0.3) - imp).norm(), 0.0, 1e-15);
  EXPECT_NEAR(w.total, imp.dot(Vec2(-0.5, 0.2)), 1e-15);
  EXPECT_NEAR(w.elastic, imp.dot(w.R * Vec2(0.1, 0.05)), 1e-15);
}

// Walls in a rigid rotation omega about a pivot p (v_j = omega x (x_j - p)), 400 fluid particles
// scattered against them with random velocities, fluid-fluid collisions included: the walls'
// collision work equals omega times the change of the fluid's angular momentum about p, because
// every impulse is central (along x_j - x_i) and fluid-fluid pairs cancel. This is what makes
// wall_work comparable with post/stability.py's angular-momentum balance. Tolerance 1e-12
// relative to the sum of |impulse . v_wall|.
TEST(Collision, WallWorkIsTheTorqueWorkOfARigidRoll) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Particles P;
  const double l0 = 0.01, omega = 0.7;
  const Vec2 pivot(0.05, -0.3);
  for (int k = 0; k < 40; ++k) P.add(Kind::Wall, Vec2(k * l0, 0.0));
  for (int k = 0; k < 40; ++k) P.add(Kind::Dummy, Vec2(k * l0, -l0));
  for (int k = 0; k < 400; ++k) P.add(Kind::Fluid, Vec2(0.4 * U(rng), 0.003 + 0.05 * U(rng)));
  for (int k = 0; k < P.size(); ++k) {
    const Vec2 r = P.x[k] - pivot;
    P.v[k] = P.kind[k] == Kind::Fluid ? Vec2(U(rng) - 0.5, U(rng) - 0.8) : Vec2(-omega * r.y(), omega * r.x());
  }
  const std::vector<Vec2> x0 = P.x, v0 = P.v;
  NeighborList nl;
  nl.build(P.x, std::vector<std::uint8_t>(P.size(), 1), 2.1 * l0);
  CollisionWallWork w;
  std::vector<Vec2> dv;
  const int hits = apply_collisions(P, nl, CollisionParams{0.2, 0.8 * l0}, 1e-4, dv, &w);
  double dl = 0.0, scale = 0.0;
  for (int k = 0; k < P.size(); ++k)
    if (P.kind[k] == Kind::Fluid) {
      dl += cross(x0[k] - pivot, P.v[k] - v0[k]);
      scale += (P.v[k] - v0[k]).norm() * v0[k].norm();
    }
  std::printf("[ measured ] %d collisions: wall work %.12e, omega dL %.12e (per unit mass)\n", hits, w.total,
              omega * dl);
  ASSERT_GT(hits, 20);
  EXPECT_NE(w.total, 0.0);
  EXPECT_NEAR(w.total, omega * dl, 1e-12 * scale);
  EXPECT_EQ(w.elastic, 0.0);  // rigid walls: no v_ext
}
