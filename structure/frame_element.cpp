#include "structure/frame_element.hpp"

namespace fsi::structure {

Mat6 local_stiffness(double L, const FrameSection& sec) {
  const double a = sec.ea_n / L;
  const double EI = sec.ei_n_m2;
  const double k12 = 12.0 * EI / (L * L * L), k6 = 6.0 * EI / (L * L);
  const double k4 = 4.0 * EI / L, k2 = 2.0 * EI / L;
  Mat6 k;
  // clang-format off
  k <<  a,    0,    0,  -a,    0,    0,
        0,  k12,   k6,   0, -k12,   k6,
        0,   k6,   k4,   0,  -k6,   k2,
       -a,    0,    0,   a,    0,    0,
        0, -k12,  -k6,   0,  k12,  -k6,
        0,   k6,   k2,   0,  -k6,   k4;
  // clang-format on
  return k;
}

Mat6 local_consistent_mass(double L, const FrameSection& sec) {
  const double ma = sec.rho_a_kg_m * L / 6.0;
  const double mb = sec.rho_a_kg_m * L / 420.0;
  const double L2 = L * L;
  Mat6 m;
  // clang-format off
  m << 2 * ma,          0,           0,     ma,           0,           0,
            0,   156 * mb,   22 * L * mb,      0,     54 * mb,  -13 * L * mb,
            0, 22 * L * mb,    4 * L2 * mb,     0,  13 * L * mb,   -3 * L2 * mb,
           ma,          0,           0, 2 * ma,           0,           0,
            0,    54 * mb,   13 * L * mb,      0,    156 * mb,  -22 * L * mb,
            0, -13 * L * mb,  -3 * L2 * mb,     0, -22 * L * mb,    4 * L2 * mb;
  // clang-format on
  return m;
}

Mat6 rotation(double c, double s) {
  Mat6 t = Mat6::Zero();
  for (int n = 0; n < 2; ++n) {
    const int o = 3 * n;
    t(o, o) = c;
    t(o, o + 1) = s;
    t(o + 1, o) = -s;
    t(o + 1, o + 1) = c;
    t(o + 2, o + 2) = 1.0;
  }
  return t;
}

Vec6 consistent_line_load(double L, double q1, double q2) {
  Vec6 f;
  f << 0.0, L * (7.0 * q1 + 3.0 * q2) / 20.0, L * L * (3.0 * q1 + 2.0 * q2) / 60.0, 0.0,
      L * (3.0 * q1 + 7.0 * q2) / 20.0, -L * L * (2.0 * q1 + 3.0 * q2) / 60.0;
  return f;
}

Vec6 consistent_line_load_global(const Vec2& a, const Vec2& b, const Vec2& w1, const Vec2& w2) {
  const Vec2 d = b - a;
  const double L = d.norm();
  const double c = d.x() / L, s = d.y() / L;
  const double axial1 = c * w1.x() + s * w1.y(), axial2 = c * w2.x() + s * w2.y();
  const double trans1 = -s * w1.x() + c * w1.y(), trans2 = -s * w2.x() + c * w2.y();
  Vec6 local = consistent_line_load(L, trans1, trans2);
  local(0) = L * (2.0 * axial1 + axial2) / 6.0;
  local(3) = L * (axial1 + 2.0 * axial2) / 6.0;
  return rotation(c, s).transpose() * local;
}

}  // namespace fsi::structure
