// Frame element: consistent line loads against their closed forms and integrals, rigid-body
// properties of K and M. Tolerances are round-off level (exact formulas).
#include "structure/frame_element.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace fsi::structure;

namespace {
const FrameSection kSection{40e9 * 0.004, 40e9 * 0.004 * 0.004 * 0.004 / 12.0, 1800.0 * 0.004};
}

// Uniform q on an element of length L: (qL/2, qL^2/12, qL/2, -qL^2/12) (e.g. Cook et al. 4th ed.,
// Fig. 2.4-2). Tolerance 1e-12 relative (closed form, round-off only).
TEST(ConsistentLineLoad, UniformMatchesClosedForm) {
  const double L = 0.9 / 229, q = 1234.5;
  const Vec6 f = consistent_line_load(L, q, q);
  const double tol = 1e-12;
  EXPECT_EQ(f(0), 0.0);
  EXPECT_EQ(f(3), 0.0);
  EXPECT_NEAR(f(1), q * L / 2, tol * q * L);
  EXPECT_NEAR(f(2), q * L * L / 12, tol * q * L * L);
  EXPECT_NEAR(f(4), q * L / 2, tol * q * L);
  EXPECT_NEAR(f(5), -q * L * L / 12, tol * q * L * L);
}

// A linearly varying load: the forces sum to the integral L (q1 + q2) / 2 and the static moment
// about node 1, M1 + M2 + F2 L, equals int q x dx = L^2 (q1 + 2 q2) / 6 (exact; 1e-12 relative).
TEST(ConsistentLineLoad, LinearLoadResultantsAreExact) {
  const double L = 0.37;
  for (auto [q1, q2] : {std::pair{1.0, 0.0}, {0.0, 1.0}, {-3.5, 7.25}, {1e4, 1e4}}) {
    const Vec6 f = consistent_line_load(L, q1, q2);
    const double scale = std::abs(q1) + std::abs(q2);
    EXPECT_NEAR(f(1) + f(4), L * (q1 + q2) / 2, 1e-12 * scale * L);
    EXPECT_NEAR(f(2) + f(5) + f(4) * L, L * L * (q1 + 2 * q2) / 6, 1e-12 * scale * L * L);
  }
}

// The global version on a rotated element: force sum L (w1 + w2) / 2 for any vector load, and the
// transverse part equals the rotated local result.
TEST(ConsistentLineLoad, GlobalVersionOnRotatedElement) {
  const Vec2 a{0.1, 0.2}, b{0.4, -0.2};  // L = 0.5
  const double L = (b - a).norm();
  const Vec2 w1{3.0, -1.0}, w2{-2.0, 5.0};
  const Vec6 f = consistent_line_load_global(a, b, w1, w2);
  const Vec2 sum = f.segment<2>(0) + f.segment<2>(3);
  EXPECT_NEAR((sum - L * (w1 + w2) / 2).norm(), 0.0, 1e-12 * 10);
  // Pure transverse load along the element normal n = (-s, c): same as the local formula.
  const Vec2 t = (b - a) / L, n{-t.y(), t.x()};
  const Vec6 g = consistent_line_load_global(a, b, 2.0 * n, 7.0 * n);
  const Vec6 local = rotation(t.x(), t.y()) * g;
  EXPECT_NEAR((local - consistent_line_load(L, 2.0, 7.0)).norm(), 0.0, 1e-12 * 10);
}

// K of a rotated element annihilates rigid translations and the rigid rotation; M gives the
// element mass rho A L for a rigid translation in any direction.
TEST(FrameElement, RigidBodyPropertiesOfStiffnessAndMass) {
  const double L = 0.05, c = std::cos(0.7), s = std::sin(0.7);
  const Mat6 t = rotation(c, s);
  const Mat6 k = t.transpose() * local_stiffness(L, kSection) * t;
  const Mat6 m = t.transpose() * local_consistent_mass(L, kSection) * t;
  Vec6 tx, ty, rz;
  tx << 1, 0, 0, 1, 0, 0;
  ty << 0, 1, 0, 0, 1, 0;
  // Rotation about node 1: node 2 at (L c, L s) moves by (-L s, L c).
  rz << 0, 0, 1, -L * s, L * c, 1;
  const double kscale = k.cwiseAbs().maxCoeff();
  EXPECT_LT((k * tx).norm(), 1e-12 * kscale);
  EXPECT_LT((k * ty).norm(), 1e-12 * kscale);
  EXPECT_LT((k * rz).norm(), 1e-12 * kscale * L);
  const double mass = kSection.rho_a_kg_m * L;
  EXPECT_NEAR(tx.dot(m * tx), mass, 1e-12 * mass);
  EXPECT_NEAR(ty.dot(m * ty), mass, 1e-12 * mass);
  EXPECT_LT((k - k.transpose()).norm(), 1e-14 * kscale);
  EXPECT_LT((m - m.transpose()).norm(), 1e-14 * mass);
}
