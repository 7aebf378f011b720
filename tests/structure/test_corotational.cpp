// The co-rotational beam (structure/corotational_solver.hpp) against closed-form large-deflection
// results of Euler's elastica, and against the linear beam-fem where displacements are small.
#include "common/error.hpp"
#include "structure/corotational_solver.hpp"
#include "structure/newmark_solver.hpp"

#include "beams.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace fsi::structure {
namespace {

using test::ei;
using test::paper_beam;

constexpr double kL = 0.5;

FrameModel cantilever(int elements) {
  return FrameModel({paper_beam("arm", kL, elements, Support::Clamped, Support::Free)});
}

int tip_node(const FrameModel& m) { return m.mesh().beam_nodes[0].back(); }

Vec2 tip_position(const FrameSolver& s) {
  const FrameModel& m = s.model();
  const int tip = tip_node(m);
  const Eigen::VectorXd& u = s.state().displacement;
  return m.mesh().nodes[tip] + Vec2(u[3 * tip], u[3 * tip + 1]);
}

// Pure end moment M: constant curvature M / EI, so the cantilever bends into a circular arc of
// radius R = EI / M; the tip of a beam from (0, 0) along +x sits at (R sin(L/R), R (1 - cos(L/R)))
// (Euler's elastica; the standard co-rotational check, e.g. Battini 2002, paper I). M = pi EI/L
// makes a half circle (tip at (0, 2L/pi), turned by pi); 2 pi EI/L a full circle (tip back at
// the root, turned by 2 pi). 40 elements; measured: half circle 1.6e-4 L off, full circle 3e-16 L.
// Tolerance 5e-4 L.
TEST(Corotational, EndMomentRollsTheCantileverIntoACircle) {
  for (const double turns : {0.5, 1.0}) {
    const FrameModel m = cantilever(40);
    CorotationalSolver s(m, StructureParams{});
    const double M = 2.0 * M_PI * turns * ei(m.beams()[0]) / kL;
    Eigen::VectorXd f = Eigen::VectorXd::Zero(m.nodal_size());
    f[3 * tip_node(m) + 2] = M;
    s.solve_static(f);
    const double R = kL / (2.0 * M_PI * turns);
    const Vec2 exact(R * std::sin(kL / R), R * (1.0 - std::cos(kL / R)));
    const Vec2 tip = tip_position(s);
    EXPECT_LT((tip - exact).norm(), 5e-4 * kL) << turns << " turns: tip (" << tip.transpose() << "), exact ("
                                               << exact.transpose() << ")";
    EXPECT_NEAR(s.state().displacement[3 * tip_node(m) + 2], 2.0 * M_PI * turns, 1e-6);
  }
}

// Tip load of fixed direction, P L^2 / EI = 1 (Mattiasson 1981, Int. J. Numer. Meth. Eng. 17,
// Table I, from the elliptic-integral solution of the elastica; Bisshopp & Drucker 1945): tip
// deflection w/L = 0.30172 across the beam, shortening u/L = 0.05643 along it, tip rotation
// 0.46135 rad. A linear beam gives w/L = 1/3 and no shortening. 40 elements; measured
// 0.056426, 0.301727, 0.461359 rad. Tolerance 5e-5 (the reference's five digits).
TEST(Corotational, TipLoadFollowsTheElastica) {
  const FrameModel m = cantilever(40);
  CorotationalSolver s(m, StructureParams{});
  const double P = ei(m.beams()[0]) / (kL * kL);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.nodal_size());
  f[3 * tip_node(m) + 1] = -P;
  s.solve_static(f);
  const Vec2 tip = tip_position(s);
  EXPECT_NEAR((kL - tip.x()) / kL, 0.05643, 5e-5);
  EXPECT_NEAR(-tip.y() / kL, 0.30172, 5e-5);
  EXPECT_NEAR(-s.state().displacement[3 * tip_node(m) + 2], 0.46135, 5e-5);
}

// Small displacements: the co-rotational element is the linear frame element to first order.
// Static: a tip load of deflection 1e-5 L gives beam-fem's static solution to ~1e-5 relative (the
// nonlinear terms scale with the deflection over the length); tolerance 1e-4. Dynamic: the step
// response over 300 steps of 1e-4 s (1.5 periods of the first mode) follows beam-fem's; the
// HHT-alpha integrator differs from the trapezoidal rule by its damping of the high modes and a
// period error of order (omega dt)^2; measured 3.2e-4 of the largest deflection; tolerance 1e-2.
TEST(Corotational, SmallDisplacementsAreTheLinearBeam) {
  const FrameModel m = cantilever(20);
  StructureParams p;
  p.rayleigh_alpha1 = 0.5;
  p.rayleigh_alpha2 = 1e-5;
  CorotationalSolver nl(m, p);
  NewmarkSolver lin(m, p);
  const double P = 1e-5 * 3.0 * ei(m.beams()[0]) / (kL * kL * kL) * kL;  // static deflection 1e-5 L
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.nodal_size());
  f[3 * tip_node(m) + 1] = P;
  nl.solve_static(f);
  lin.solve_static(f);
  const double stat = lin.state().displacement.cwiseAbs().maxCoeff();
  EXPECT_GT(stat, 0.9e-5 * kL);
  EXPECT_LT((nl.state().displacement - lin.state().displacement).cwiseAbs().maxCoeff(), 1e-4 * stat);

  CorotationalSolver nl2(m, p);
  NewmarkSolver lin2(m, p);
  nl2.set_loads(f);
  lin2.set_loads(f);
  double worst = 0.0, largest = 0.0;
  for (int k = 0; k < 300; ++k) {
    nl2.advance(1e-4);
    lin2.advance(1e-4);
    worst = std::max(worst, (nl2.state().displacement - lin2.state().displacement).cwiseAbs().maxCoeff());
    largest = std::max(largest, lin2.state().displacement.cwiseAbs().maxCoeff());
  }
  std::printf("[ measured ] step response against beam-fem: %.2e of the largest deflection\n", worst / largest);
  EXPECT_GT(largest, 5e-6 * kL);
  EXPECT_LT(worst, 1e-2 * largest) << "largest " << largest << ", worst " << worst;
}

// Released from the large static deflection of TipLoadFollowsTheElastica with no damping and no
// load, the arm swings through large rotations. HHT-alpha (alpha = -0.1) only removes energy
// (its dissipation is what keeps the stiff axial modes stable) and barely touches the swing
// itself: the energy never rises above its start by more than round-off, and loses under 2 %
// over the 0.2 s (measured: 6.8e-4 lost).
TEST(Corotational, FreeSwingLosesLittleEnergy) {
  const FrameModel m = cantilever(20);
  CorotationalSolver s(m, StructureParams{});
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.nodal_size());
  f[3 * tip_node(m) + 1] = -ei(m.beams()[0]) / (kL * kL);
  s.solve_static(f);
  const Eigen::VectorXd u0 = s.state().displacement;
  const double e0 = s.energy();
  s.set_initial_conditions(u0, Eigen::VectorXd::Zero(m.nodal_size()), Eigen::VectorXd::Zero(m.nodal_size()));
  double lo = e0, hi = e0, up = -1.0;
  for (int k = 0; k < 2000; ++k) {  // 0.2 s: over the first mode's half period (~0.04 s)
    s.advance(1e-4);
    lo = std::min(lo, s.energy());
    hi = std::max(hi, s.energy());
    up = std::max(up, tip_position(s).y());
  }
  std::printf("[ measured ] free swing: energy %.4f J, lowest %.4f (-%.2e), highest %.4f\n", e0, lo, 1 - lo / e0, hi);
  EXPECT_GT(up, 0.2 * kL);  // it swung through to the other side
  EXPECT_LT(hi, e0 * (1 + 1e-9)) << "energy " << e0 << " J, range " << lo << " .. " << hi;
  EXPECT_GT(lo, 0.98 * e0) << "energy " << e0 << " J, range " << lo << " .. " << hi;
}

TEST(Corotational, SavedStateRestoresAndForeignStateIsRefused) {
  const FrameModel m = cantilever(8);
  CorotationalSolver s(m, StructureParams{});
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.nodal_size());
  f[3 * tip_node(m) + 1] = 50.0;
  s.set_loads(f);
  for (int k = 0; k < 20; ++k) s.advance(1e-4);
  const auto saved = s.save_state();
  const Eigen::VectorXd u = s.state().displacement;
  for (int k = 0; k < 20; ++k) s.advance(1e-4);
  s.restore_state(saved);
  EXPECT_EQ(s.state().displacement, u);
  NewmarkSolver lin(m, StructureParams{});
  EXPECT_THROW(s.restore_state(lin.save_state()), fsi::Error);
}

}  // namespace
}  // namespace fsi::structure
