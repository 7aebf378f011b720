// Frame model: node/DOF bookkeeping of joints and supports, joint errors, the nodal <-> reduced
// maps, and the resultants of the prescribed loads (exact, round-off tolerances).
#include "tests/test_support.hpp"
#include "structure/frame_model.hpp"

#include "beams.hpp"
#include "common/error.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace fsi;
using namespace fsi::structure;
using namespace fsi::structure::test;

using fsi::test::error_of;

namespace {


/// L-frame: column (0,0)-(0,h), beam (0,h)-(b,h).
std::vector<BeamSpec> l_frame(Support base) {
  BeamSpec col = paper_beam("column", 0.5, 10, base, Support::Free);
  col.end = {0.0, 0.5};
  BeamSpec beam = paper_beam("beam", 0.3, 6, Support::Free, Support::Free);
  beam.start = {0.0, 0.5};
  beam.end = {0.3, 0.5};
  return {col, beam};
}

}  // namespace

TEST(FrameModel, SingleBeamNodesAndSupports) {
  const FrameModel pinned = single_beam(kRoofLength, kRoofElements, Support::Pinned, Support::Pinned);
  EXPECT_EQ(pinned.node_count(), kRoofElements + 1);
  EXPECT_EQ(pinned.dof_count(), 3 * (kRoofElements + 1) - 4);
  EXPECT_EQ(pinned.mesh().elements.size(), static_cast<std::size_t>(kRoofElements));
  EXPECT_EQ(pinned.mesh().beam_nodes[0].front(), 0);
  EXPECT_EQ(pinned.mesh().beam_nodes[0].back(), kRoofElements);
  EXPECT_EQ(pinned.dof(0, 0), -1);
  EXPECT_EQ(pinned.dof(0, 1), -1);
  EXPECT_GE(pinned.dof(0, 2), 0);
  const FrameModel clamped = single_beam(kRoofLength, kRoofElements, Support::Clamped, Support::Free);
  EXPECT_EQ(clamped.dof_count(), 3 * (kRoofElements + 1) - 3);
  EXPECT_NEAR(clamped.mesh().nodes.back().x(), kRoofLength, 1e-15);
}

TEST(FrameModel, RigidJointSharesOneNodeHingeSharesTranslations) {
  auto beams = l_frame(Support::Clamped);
  const FrameModel rigid(beams, {{"column", "beam", JointKind::Rigid}});
  EXPECT_EQ(rigid.node_count(), 11 + 7 - 1);
  EXPECT_EQ(rigid.mesh().beam_nodes[0].back(), rigid.mesh().beam_nodes[1].front());
  EXPECT_EQ(rigid.dof_count(), 3 * rigid.node_count() - 3);

  const FrameModel hinge(beams, {{"beam", "column", JointKind::Hinge}});  // order irrelevant
  EXPECT_EQ(hinge.node_count(), 11 + 7);
  const int a = hinge.mesh().beam_nodes[0].back(), b = hinge.mesh().beam_nodes[1].front();
  EXPECT_NE(a, b);
  EXPECT_EQ(hinge.mesh().nodes[a], hinge.mesh().nodes[b]);
  EXPECT_EQ(hinge.dof(a, 0), hinge.dof(b, 0));
  EXPECT_EQ(hinge.dof(a, 1), hinge.dof(b, 1));
  EXPECT_NE(hinge.dof(a, 2), hinge.dof(b, 2));
  EXPECT_EQ(hinge.dof_count(), 3 * hinge.node_count() - 3 - 2);

  const FrameModel independent(beams, {});
  EXPECT_EQ(independent.dof_count(), 3 * independent.node_count() - 3);
}

// expand() and reduce_loads() are transposes: (P x) . f == x . (P^T f), exactly in exact
// arithmetic (1e-12 relative here). Hinge partners receive the same kinematics.
TEST(FrameModel, ExpandAndReduceLoadsAreTransposes) {
  const FrameModel hinge(l_frame(Support::Pinned), {{"column", "beam", JointKind::Hinge}});
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(hinge.dof_count(), -1.0, 2.0);
  Eigen::VectorXd f = Eigen::VectorXd::LinSpaced(hinge.nodal_size(), 3.0, -0.5);
  EXPECT_NEAR(hinge.expand(x).dot(f), x.dot(hinge.reduce_loads(f)), 1e-12 * x.size() * 3);
  EXPECT_EQ(hinge.reduce_kinematics(hinge.expand(x)), x);
  const int a = hinge.mesh().beam_nodes[0].back(), b = hinge.mesh().beam_nodes[1].front();
  const Eigen::VectorXd u = hinge.expand(x);
  EXPECT_EQ(u.segment<2>(3 * a), u.segment<2>(3 * b));
}

TEST(FrameModel, JointErrorsNameTheBeams) {
  auto beams = l_frame(Support::Clamped);
  beams[1].start = {0.1, 0.5};  // 0.1 m away from the column top
  beams[1].end = {0.4, 0.5};
  const std::string msg = error_of([&] { FrameModel(beams, {{"column", "beam", JointKind::Rigid}}); });
  EXPECT_NE(msg.find("\"column\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"beam\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("do not meet"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0.1 m apart"), std::string::npos) << msg;

  const std::string unknown =
      error_of([&] { FrameModel(l_frame(Support::Clamped), {{"column", "roof", JointKind::Hinge}}); });
  EXPECT_NE(unknown.find("unknown beam \"roof\""), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("column, beam"), std::string::npos) << unknown;

  const std::string self =
      error_of([&] { FrameModel(l_frame(Support::Clamped), {{"beam", "beam", JointKind::Rigid}}); });
  EXPECT_NE(self.find("two different beams"), std::string::npos) << self;
}

TEST(FrameModel, BeamInputErrors) {
  for (int n : {0, -3}) {
    const std::string msg = error_of([&] {
      FrameModel({paper_beam("roof", 0.9, n, Support::Pinned, Support::Pinned)});
    });
    EXPECT_EQ(msg, "beam \"roof\": elements must be >= 1, got " + std::to_string(n));
  }
  BeamSpec zero = paper_beam("roof", 0.9, 10, Support::Pinned, Support::Pinned);
  zero.end = zero.start;
  EXPECT_NE(error_of([&] { FrameModel({zero}); }).find("length 0"), std::string::npos);
  BeamSpec thin = paper_beam("roof", 0.9, 10, Support::Pinned, Support::Pinned);
  thin.thickness_m = 0.0;
  EXPECT_NE(error_of([&] { FrameModel({thin}); }).find("thickness must be > 0"), std::string::npos);
  EXPECT_NE(error_of([] { FrameModel({}); }).find("at least one"), std::string::npos);
}

// Resultants of the prescribed loads (sum of nodal forces, exact for consistent loads; 1e-12):
// uniform: p w l along outward_normal(); triangular: p w l / 2 with its centroid l/3 from the
// heavy end; self-weight: rho A l g.
TEST(FrameModel, LoadResultants) {
  BeamSpec b = paper_beam("wall", kWallLength, kWallElements, Support::Free, Support::Free);
  b.end = {0.3, 0.4};  // inclined, length 0.5
  b.width_m = 0.8;
  const FrameModel model({b});
  auto resultant = [&](const Eigen::VectorXd& f) {
    Vec2 r = Vec2::Zero();
    double moment = 0;  // about the beam start
    for (int n = 0; n < model.node_count(); ++n) {
      const Vec2 fn = f.segment<2>(3 * n), x = model.mesh().nodes[n] - b.start;
      r += fn;
      moment += f(3 * n + 2) + x.x() * fn.y() - x.y() * fn.x();
    }
    return std::pair{r, moment};
  };
  const double l = b.length(), p = 2500.0, q = p * b.width_m;
  const Vec2 n = b.outward_normal();
  LoadSpec uniform{"wall", "uniform", "start", p, "constant", 0, 0};
  auto [ru, mu] = resultant(model.pressure_loads({uniform}, 0.0));
  EXPECT_LT((ru - q * l * n).norm(), 1e-12 * q * l);
  // Moment of a uniform load about the start: q l * l/2 (sign from the normal direction).
  const double sign = b.tangent().x() * n.y() - b.tangent().y() * n.x();
  EXPECT_NEAR(mu, sign * q * l * l / 2, 1e-12 * q * l * l);

  LoadSpec tri{"wall", "triangular", "end", p, "constant", 0, 0};
  auto [rt, mt] = resultant(model.pressure_loads({tri}, 0.0));
  EXPECT_LT((rt - q * l / 2 * n).norm(), 1e-12 * q * l);
  EXPECT_NEAR(mt, sign * (q * l / 2) * (2 * l / 3), 1e-12 * q * l * l);  // centroid at 2l/3

  LoadSpec harmonic{"wall", "uniform", "start", p, "harmonic", 0, 5.0};
  auto [rh, mh] = resultant(model.pressure_loads({harmonic}, 0.05));  // sin(pi/2) = 1
  EXPECT_LT((rh - q * l * n).norm(), 1e-12 * q * l);
  (void)mh;

  const Vec2 g{0.0, -9.81};
  auto [rg, mg] = resultant(model.self_weight(g));
  EXPECT_LT((rg - b.mass_per_length() * l * g).norm(), 1e-12 * b.mass_per_length() * l * 9.81);
  (void)mg;
  StructureParams params;
  params.gravity = true;
  auto [re, me] = resultant(model.external_loads({uniform}, 0.0, params, g));
  EXPECT_LT((re - rg - ru).norm(), 1e-12 * q * l);
  (void)me;

  // In a rolling tank (motion.kind = "roll") the beams are solved in the tank frame: gravity is
  // turned by -theta(t), and with structure.motion_loads the roll's centrifugal and Euler body
  // forces are added. Their consistent nodal loads have the resultant of the exact field,
  // m l (theta'^2 r_c - theta'' e_z x r_c), r_c the beam's centre from the pivot (the field is
  // linear along the beam), to round-off.
  MotionParams roll;
  roll.kind = "roll";
  roll.amplitude_deg = 4.0;
  roll.omega_rad_s = 5.38;
  roll.pivot = {0.45, 0.0};
  const TankKinematics motion(roll);
  const double t = 0.37, th = motion.angle(t), w = motion.rate(t), dw = motion.acceleration(t);
  const Vec2 gt(-std::sin(-th) * g.y(), std::cos(-th) * g.y());  // R(-theta) (0, g_y)
  auto [rr, mr] = resultant(model.external_loads({}, t, params, g, motion));
  EXPECT_LT((rr - b.mass_per_length() * l * gt).norm(), 1e-12 * b.mass_per_length() * l * 9.81);
  EXPECT_GT(std::abs(rr.x()), 0.01 * std::abs(rr.y()));  // the turned gravity has a tank-x part
  (void)mr;
  const Vec2 rc = 0.5 * (b.start + b.end) - roll.pivot;
  const Vec2 field = w * w * rc - dw * Vec2(-rc.y(), rc.x());
  auto [rm, mm] = resultant(model.motion_loads(motion, t));
  EXPECT_LT((rm - b.mass_per_length() * l * field).norm(), 1e-12 * b.mass_per_length() * l * field.norm());
  (void)mm;
  params.gravity = false;
  params.motion_loads = true;
  auto [rx, mx] = resultant(model.external_loads({}, t, params, g, motion));
  EXPECT_LT((rx - rm).norm(), 1e-14 * rm.norm());
  (void)mx;
  EXPECT_EQ(model.motion_loads(TankKinematics(), t).norm(), 0.0);

  const std::string msg = [&] {
    try {
      LoadSpec bad = uniform;
      bad.beam = "roof";
      model.pressure_loads({bad}, 0.0);
    } catch (const fsi::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_EQ(msg, "unknown beam \"roof\"; the beams are: wall");
}

// displacement_at() reproduces the element interpolation: a rigid translation is returned
// everywhere, and at nodes it returns the nodal value.
TEST(FrameModel, DisplacementAtInterpolates) {
  BeamSpec b = paper_beam("b", 1.0, 4, Support::Free, Support::Free);
  b.end = {0.6, 0.8};
  const FrameModel model({b});
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.nodal_size());
  for (int n = 0; n < model.node_count(); ++n) u.segment<2>(3 * n) = Vec2(0.01, -0.02);
  for (double s : {0.0, 0.1, 0.5, 0.77, 1.0})
    EXPECT_LT((model.displacement_at(u, 0, s) - Vec2(0.01, -0.02)).norm(), 1e-15);
  // A rigid rotation phi about the start: point at s moves by phi * (-y, x).
  const double phi = 1e-3;
  for (int n = 0; n < model.node_count(); ++n) {
    const Vec2 x = model.mesh().nodes[n];
    u.segment<3>(3 * n) << -phi * x.y(), phi * x.x(), phi;
  }
  for (double s : {0.13, 0.5, 0.9}) {
    const Vec2 x = b.start + s * (b.end - b.start);
    EXPECT_LT((model.displacement_at(u, 0, s) - phi * Vec2(-x.y(), x.x())).norm(), 1e-15);
  }
}
