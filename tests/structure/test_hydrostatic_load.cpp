// Hydrostatic [[load]]s: p = rho |g| max(0, level - y) on a vertical wall, integrated exactly
// across the free-surface kink.
#include "structure/frame_model.hpp"
#include "structure/static_analysis.hpp"

#include <gtest/gtest.h>

using namespace fsi;
using fsi::structure::FrameModel;

namespace {
BeamSpec wall(int elements) {
  BeamSpec b;
  b.name = "left";
  b.start = {-0.45, 0.0};
  b.end = {-0.45, 0.508};
  b.fluid_side = "right";
  b.elements = elements;
  return b;
}
LoadSpec hydro(double level) {
  LoadSpec l;
  l.beam = "left";
  l.distribution = "hydrostatic";
  l.level_m = level;
  return l;
}
}  // namespace

TEST(HydrostaticLoad, FullHeightEqualsTriangularLoad) {
  // Level at the top of the wall: the same load as a triangular one of rho g l at the bottom.
  const FrameModel m({wall(126)});
  LoadSpec tri;
  tri.beam = "left";
  tri.distribution = "triangular";
  tri.heavy_end = "start";
  tri.pressure_pa = 998.0 * 9.81 * 0.508;
  const Eigen::VectorXd a = m.pressure_loads({hydro(0.508)}, 0.0);
  const Eigen::VectorXd b = m.pressure_loads({tri}, 0.0);
  EXPECT_LE((a - b).norm(), 1e-12 * b.norm());
}

TEST(HydrostaticLoad, PartialDepthResultantAndMomentAreExact) {
  // Water 0.356 m deep on a 0.508 m wall, element boundaries not at the surface (127 elements):
  // resultant rho g h^2 / 2 (per metre), acting outward (-x), with its moment about the bottom
  // rho g h^3 / 6 (resultant at h/3); to 1e-12.
  const double h = 0.356, rho_g = 998.0 * 9.81;
  const FrameModel m({wall(127)});
  const Eigen::VectorXd f = m.pressure_loads({hydro(h)}, 0.0);
  double fx = 0.0, fy = 0.0, moment = 0.0;
  for (int i = 0; i < m.node_count(); ++i) {
    fx += f[3 * i];
    fy += f[3 * i + 1];
    const Vec2 x = m.mesh().nodes[i];
    moment += (x.x() + 0.45) * f[3 * i + 1] - x.y() * f[3 * i] + f[3 * i + 2];
  }
  EXPECT_NEAR(fx, -rho_g * h * h / 2, 1e-12 * rho_g * h * h);
  EXPECT_NEAR(fy, 0.0, 1e-12 * rho_g * h * h);
  EXPECT_NEAR(moment, rho_g * h * h * h / 6, 1e-12 * rho_g * h * h * h);
}

TEST(HydrostaticLoad, StaticDeflectionConvergesWithElements) {
  // The S1 deflection under the paper's still water: the 126-element value agrees with a
  // 1016-element one to 1e-6 relative (the kink is integrated exactly, so no element is special).
  auto s1 = [](int ne) {
    const FrameModel m({wall(ne)});
    const Eigen::VectorXd u = fsi::structure::solve_static(m, m.pressure_loads({hydro(0.356)}, 0.0));
    return -m.displacement_at(u, 0, 0.5).x();
  };
  const double coarse = s1(126), fine = s1(1016);
  EXPECT_GT(coarse, 0.0);
  EXPECT_NEAR(coarse, fine, 1e-6 * fine);
}
