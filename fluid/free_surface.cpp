#include "fluid/free_surface.hpp"

#include <cmath>

namespace fsi::fluid {

void number_density(const std::vector<Vec2>& x, const NeighborList& nl, const Kernel& w,
                    const std::vector<std::uint8_t>& has_list, std::vector<double>& n) {
  const int np = static_cast<int>(x.size());
  n.resize(x.size());
  const double re2 = w.radius() * w.radius();
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    if (!has_list[i]) continue;
    double s = 0.0;
    for (int k = nl.begin(i); k < nl.end_within(i, w.radius()); ++k) {
      const double r2 = (x[nl.at(k)] - x[i]).squaredNorm();
      if (r2 < re2) s += w(std::sqrt(r2));
    }
    n[i] = s;
  }
}

void detect_free_surface(const Particles& P, const std::vector<Vec2>& x, const NeighborList& nl, const Kernel& w,
                         double n0, double l0, const SurfaceParams& sp, const std::vector<double>& n,
                         std::vector<std::uint8_t>& surface) {
  const int np = P.size();
  surface.assign(x.size(), 0);
  const double re2 = w.radius() * w.radius();
  const double fmax = sp.asymmetry * l0;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < np; ++i) {
    if (P.kind[i] == Kind::Dummy) continue;
    if (n[i] >= sp.beta * n0) continue;
    if (n[i] < sp.beta_low * n0 || (P.kind[i] == Kind::Wall && sp.walls_by_density)) {
      surface[i] = 1;
      continue;
    }
    Vec2 F = Vec2::Zero();
    for (int k = nl.begin(i); k < nl.end_within(i, w.radius()); ++k) {
      const int j = nl.at(k);
      const Vec2 r = x[i] - x[j];
      const double r2 = r.squaredNorm();
      if (r2 < re2) F += w(std::sqrt(r2)) * r;
    }
    if (F.norm() / n0 > fmax) surface[i] = 1;
  }
}

}  // namespace fsi::fluid
