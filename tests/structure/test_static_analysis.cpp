// Static deflections against closed-form beam theory: simply supported beams under uniform and
// triangular (hydrostatic) loads, cantilevers built from two beams, a Gerber beam with a hinge,
// an L-frame with a rigid corner, and mechanism detection.
#include "structure/static_analysis.hpp"

#include "beams.hpp"
#include "common/error.hpp"
#include "structure/registry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace fsi;
using namespace fsi::structure;
using namespace fsi::structure::test;

namespace {

/// Outward deflection [m] at fraction s of beam 0.
double deflection(const FrameModel& m, const Eigen::VectorXd& u, double s, int beam = 0) {
  return m.displacement_at(u, beam, s).dot(m.beams()[beam].outward_normal());
}

/// Maximum outward deflection over beam 0, sampled every 1e-4 of the length, and where.
std::pair<double, double> max_deflection(const FrameModel& m, const Eigen::VectorXd& u) {
  double best = -1e300, where = 0;
  for (int i = 0; i <= 10000; ++i) {
    const double s = i * 1e-4, d = deflection(m, u, s);
    if (d > best) best = d, where = s;
  }
  return {best, where};
}

Eigen::VectorXd tip_load(const FrameModel& m, int node, const Vec2& force) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.nodal_size());
  f.segment<2>(3 * node) = force;
  return f;
}

}  // namespace

// Uniform load on a simply supported beam: w_max = 5 q l^4 / (384 EI) at mid-span (Roark's
// Formulas for Stress and Strain, Table 8.1 case 2e). Tolerance 0.5% (acceptance figure); the
// FE nodal values are exact for Hermite elements with consistent loads, so the error is that of
// the cubic interpolation inside an element.
TEST(StaticDeflection, UniformLoadSimplySupported) {
  const FrameModel m = single_beam(kRoofLength, kRoofElements, Support::Pinned, Support::Pinned);
  const double p = 1000.0;  // [Pa], width 1 m -> q = 1000 N/m
  const LoadSpec load{"beam", "uniform", "start", p, "constant", 0, 0};
  const Eigen::VectorXd u = solve_static(m, m.pressure_loads({load}, 0.0));
  const BeamSpec& b = m.beams()[0];
  const double expected = 5 * p * b.width_m * std::pow(b.length(), 4) / (384 * ei(b));
  const auto [wmax, at] = max_deflection(m, u);
  std::printf("[ measured ] uniform SS: w_max %.6e m at %.4f l, expected %.6e m (rel err %.2e)\n",
              wmax, at, expected, wmax / expected - 1);
  EXPECT_NEAR(wmax, expected, 0.005 * expected);
  EXPECT_NEAR(at, 0.5, 1e-3);
}

// Triangular load q0 at the heavy end, 0 at the other, simply supported:
// w(x) = q0 x (l - x)(... ) with x from the light end: w = q0 x (7 l^4 - 10 l^2 x^2 + 3 x^4) /
// (360 l EI); maximum at x = l sqrt(1 - sqrt(8/15)) = 0.5193 l from the light end, i.e. 0.4807 l
// from the heavy end, w_max = 0.006522 q0 l^4 / EI (Roark Table 8.1 case 2e with w_a = 0).
// Tolerance 0.5% on w_max, 1e-3 l on its location.
TEST(StaticDeflection, TriangularLoadSimplySupported) {
  for (const char* heavy : {"start", "end"}) {
    const FrameModel m = single_beam(kRoofLength, kRoofElements, Support::Pinned, Support::Pinned);
    const double p = 1000.0;
    const LoadSpec load{"beam", "triangular", heavy, p, "constant", 0, 0};
    const Eigen::VectorXd u = solve_static(m, m.pressure_loads({load}, 0.0));
    const BeamSpec& b = m.beams()[0];
    const double l = b.length(), q0 = p * b.width_m;
    const double xi = std::sqrt(1 - std::sqrt(8.0 / 15.0));  // from the light end
    const double exact = q0 * xi * l * (7 - 10 * xi * xi + 3 * std::pow(xi, 4)) * std::pow(l, 4) /
                         (360 * l * ei(b));
    const double quoted = 0.006522 * q0 * std::pow(l, 4) / ei(b);
    const auto [wmax, at] = max_deflection(m, u);
    const double from_heavy = std::string(heavy) == "start" ? at : 1 - at;
    std::printf("[ measured ] triangular SS (heavy %s): w_max %.6e m at %.4f l from heavy end, "
                "exact %.6e (rel err %.2e), quoted %.6e\n",
                heavy, wmax, from_heavy, exact, wmax / exact - 1, quoted);
    EXPECT_NEAR(wmax, exact, 0.005 * exact);
    EXPECT_NEAR(wmax, quoted, 0.005 * quoted);
    EXPECT_NEAR(from_heavy, 1 - xi, 1e-3);
    EXPECT_NEAR(from_heavy, 0.481, 1e-3);
  }
}

// A cantilever made of two collinear beams joined rigidly behaves as one beam: tip deflection
// P l^3 / (3 EI) (Roark Table 8.1 case 1a). Hermite elements are nodally exact for point loads,
// so the tolerance is round-off (1e-9 relative).
TEST(Frames, CantileverOfTwoRigidlyJoinedBeams) {
  BeamSpec a = paper_beam("a", 0.4, 7, Support::Clamped, Support::Free);
  BeamSpec b = paper_beam("b", 0.5, 9, Support::Free, Support::Free);
  b.start = {0.4, 0.0};
  b.end = {0.9, 0.0};
  const FrameModel m({a, b}, {{"a", "b", JointKind::Rigid}});
  const double P = 10.0, l = 0.9;
  const int tip = m.mesh().beam_nodes[1].back();
  const Eigen::VectorXd u = solve_static(m, tip_load(m, tip, {0.0, -P}));
  const double expected = P * l * l * l / (3 * ei(a));
  std::printf("[ measured ] two-beam cantilever tip %.9e m, P l^3/3EI %.9e m\n", -u(3 * tip + 1),
              expected);
  EXPECT_NEAR(-u(3 * tip + 1), expected, 1e-9 * expected);
  // Tip rotation P l^2 / (2 EI).
  EXPECT_NEAR(-u(3 * tip + 2), P * l * l / (2 * ei(a)), 1e-9 * P * l * l / (2 * ei(a)));
}

// Gerber beam: a clamped beam a (length la) carries, through a hinge at its tip, a beam b pinned
// at its far end. With a point load P at the hinge, b is a two-force link with no transverse
// load and carries nothing, so the hinge deflects as a cantilever tip: P la^3 / (3 EI).
// With a rigid joint instead, the same geometry is a propped cantilever (clamped at 0, pinned at
// L = la + lb) loaded at x = la: prop reaction R = P la^2 (3L - la) / (2 L^3) and deflection
// P la^3 / (3 EI) - R la^2 (3 L - la) / (6 EI) (superposition, Roark Table 8.1 cases 1a, 1e).
// Both nodally exact: tolerance 1e-9 relative.
TEST(Frames, HingeReleasesTheMomentRigidJointDoesNot) {
  const double la = 0.3, lb = 0.6, L = la + lb, P = 5.0;
  BeamSpec a = paper_beam("a", la, 6, Support::Clamped, Support::Free);
  BeamSpec b = paper_beam("b", lb, 12, Support::Free, Support::Pinned);
  b.start = {la, 0.0};
  b.end = {L, 0.0};
  const double EI = ei(a);
  for (JointKind kind : {JointKind::Hinge, JointKind::Rigid}) {
    const FrameModel m({a, b}, {{"a", "b", kind}});
    const int joint = m.mesh().beam_nodes[0].back();
    const Eigen::VectorXd u = solve_static(m, tip_load(m, joint, {0.0, -P}));
    const double R = P * la * la * (3 * L - la) / (2 * L * L * L);
    const double expected = kind == JointKind::Hinge
                                ? P * la * la * la / (3 * EI)
                                : P * la * la * la / (3 * EI) - R * la * la * (3 * L - la) / (6 * EI);
    std::printf("[ measured ] %s joint: deflection %.9e m, expected %.9e m\n",
                kind == JointKind::Hinge ? "hinge" : "rigid", -u(3 * joint + 1), expected);
    EXPECT_NEAR(-u(3 * joint + 1), expected, 1e-9 * expected);
    if (kind == JointKind::Hinge) {
      // Beam b rotates rigidly about its pin: its rotations differ from a's tip rotation.
      const int b0 = m.mesh().beam_nodes[1].front();
      EXPECT_NEAR(u(3 * b0 + 2), -u(3 * joint + 1) / lb, 1e-9 * expected / lb);
      EXPECT_GT(std::abs(u(3 * joint + 2) - u(3 * b0 + 2)), 1e-3 * expected / lb);
    }
  }
}

// L-frame with a rigid corner: column clamped at (0,0), height h, beam of length c from its top,
// vertical load P down at the free tip. Tip deflections (unit-load method, bending + column
// axial shortening): down P c^3/(3EI) + P c^2 h/EI + P h/EA; sideways (column sway under the
// corner moment P c) P c h^2 / (2 EI) towards +x. Nodally exact: tolerance 1e-9 relative.
TEST(Frames, LFrameWithRigidCorner) {
  const double h = 0.5, c = 0.3, P = 2.0;
  BeamSpec col = paper_beam("column", h, 10, Support::Clamped, Support::Free);
  col.end = {0.0, h};
  BeamSpec beam = paper_beam("beam", c, 6, Support::Free, Support::Free);
  beam.start = {0.0, h};
  beam.end = {c, h};
  const FrameModel m({col, beam}, {{"column", "beam", JointKind::Rigid}});
  const int tip = m.mesh().beam_nodes[1].back();
  const Eigen::VectorXd u = solve_static(m, tip_load(m, tip, {0.0, -P}));
  const double EI = ei(col), EA = col.youngs_modulus_pa * col.area();
  const double down = P * c * c * c / (3 * EI) + P * c * c * h / EI + P * h / EA;
  const double side = P * c * h * h / (2 * EI);
  std::printf("[ measured ] L-frame tip: down %.9e (expected %.9e), side %.9e (expected %.9e)\n",
              -u(3 * tip + 1), down, u(3 * tip), side);
  EXPECT_NEAR(-u(3 * tip + 1), down, 1e-9 * down);
  EXPECT_NEAR(u(3 * tip), side, 1e-9 * side);
}

// The same L-frame with a hinged corner and a free beam is a mechanism, as is a free beam.
TEST(Frames, MechanismIsReported) {
  BeamSpec col = paper_beam("column", 0.5, 10, Support::Clamped, Support::Free);
  col.end = {0.0, 0.5};
  BeamSpec beam = paper_beam("beam", 0.3, 6, Support::Free, Support::Free);
  beam.start = {0.0, 0.5};
  beam.end = {0.3, 0.5};
  const FrameModel hinged({col, beam}, {{"column", "beam", JointKind::Hinge}});
  const int tip = hinged.mesh().beam_nodes[1].back();
  EXPECT_THROW(solve_static(hinged, tip_load(hinged, tip, {0.0, -1.0})), fsi::Error);
  const FrameModel free_beam = single_beam(0.9, 10, Support::Free, Support::Free);
  try {
    solve_static(free_beam, Eigen::VectorXd::Zero(free_beam.nodal_size()));
    FAIL() << "no error for a free beam";
  } catch (const fsi::Error& e) {
    EXPECT_NE(std::string(e.what()).find("mechanism"), std::string::npos) << e.what();
  }
  // A pinned-pinned beam is not a mechanism (rotation DOFs remain, but K is regular).
  const FrameModel ss = single_beam(0.9, 10, Support::Pinned, Support::Pinned);
  EXPECT_NO_THROW(solve_static(ss, Eigen::VectorXd::Zero(ss.nodal_size())));
}

// Every solver's solve_static(): beam-fem equals the static analysis exactly; modal with all
// modes equals it to 1e-8 relative (round-off of the dense eigen-solve). beam-corotational is
// geometrically nonlinear: at this load the wall deflects ~5 mm, more than its 4 mm thickness,
// and the pinned end's membrane tension stiffens it (measured 22 % less deflection, as it
// should); it is compared at 1e-4 of the load, where the nonlinear terms ((w/t)^2 ~ 1e-8) vanish:
// tolerance 1e-6.
TEST(StaticDeflection, SolversSolveStaticAgree) {
  const FrameModel m = single_beam(kWallLength, 40, Support::Clamped, Support::Pinned);
  const LoadSpec load{"beam", "triangular", "start", 3000.0, "constant", 0, 0};
  const Eigen::VectorXd f = m.pressure_loads({load}, 0.0);
  const Eigen::VectorXd u = solve_static(m, f);
  StructureParams params;
  params.modes = m.dof_count();
  for (const auto& name : structure_solver_names()) {
    auto solver = make_structure_solver(name, m, params);
    const bool nonlinear = name == "beam-corotational";
    const double scale = nonlinear ? 1e-4 : 1.0;
    solver->solve_static(scale * f);
    const double err = (solver->state().displacement - scale * u).norm() / (scale * u.norm());
    std::printf("[ measured ] %s static vs K\\f (load x %g): relative difference %.2e\n", name.c_str(), scale, err);
    EXPECT_LT(err, nonlinear ? 1e-6 : 1e-8) << name;
  }
}
