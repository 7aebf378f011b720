#include "fluid/motion.hpp"

#include <Eigen/Geometry>

namespace fsi::fluid {

void TankMotion::apply(Particles& P, double t) const {
  const double th = angle(t), w = rate(t);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(th).toRotationMatrix();
  const Vec2 p = pivot();
  const int n = P.size();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    if (P.kind[i] == Kind::Fluid) continue;
    const Vec2 rel = R * (P.x_ref[i] + P.d_ext[i] - p);
    P.x[i] = p + rel;
    P.v[i] = w * Vec2(-rel.y(), rel.x()) + R * P.v_ext[i];
  }
}

}  // namespace fsi::fluid
