#include "fluid/kernel.hpp"

#include <cmath>

#include "common/error.hpp"

namespace fsi::fluid {

KernelKind kernel_from_name(const std::string& name) {
  if (name == "nonsingular") return KernelKind::NonSingular;
  if (name == "classic") return KernelKind::Classic;
  FSI_FAIL("fluid.kernel: unknown kernel '" << name << "'. Valid choices are: nonsingular, classic");
}

const char* to_string(KernelKind k) { return k == KernelKind::NonSingular ? "nonsingular" : "classic"; }

Kernel::Kernel(KernelKind kind, double re_m) : kind_(kind), re_(re_m) {
  FSI_CHECK(re_m > 0.0, "kernel radius must be > 0, got " << re_m);
}

LatticeConstants lattice_constants(const Kernel& w, double l0_m) {
  FSI_CHECK(l0_m > 0.0, "fluid.l0 must be > 0, got " << l0_m);
  const int m = static_cast<int>(std::ceil(w.radius() / l0_m)) + 1;
  double sum_w = 0.0, sum_wr2 = 0.0;
  for (int a = -m; a <= m; ++a)
    for (int b = -m; b <= m; ++b) {
      if (a == 0 && b == 0) continue;
      const double r = l0_m * std::sqrt(double(a * a + b * b));
      const double wr = w(r);
      sum_w += wr;
      sum_wr2 += wr * r * r;
    }
  FSI_CHECK(sum_w > 0.0, "kernel radius " << w.radius() << " m reaches no neighbour at l0 = " << l0_m
                                          << " m; use a radius > 1 l0");
  return {sum_w, sum_wr2 / sum_w};
}

}  // namespace fsi::fluid
