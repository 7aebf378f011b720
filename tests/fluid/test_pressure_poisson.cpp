// PPE on a still column: one step from rest gives the hydrostatic pressure.
// From rest u* = g dt in the fluid and 0 on the walls; the PPE's divergence source then asks for
// the pressure that cancels u* at the walls, i.e. p = rho g (depth) in the continuum. Discretely
// the free surface (p = 0 on the top row, at depth l0/2) and the wall layer shift it by O(l0):
// tolerance 3 % of rho g h at mid-depth and below (no published reference; the discretisation
// error estimate l0/h = 2.5 % at l0 = h/40).
#include <gtest/gtest.h>

#include "fluid/mps_solver.hpp"
#include "scenes.hpp"

using namespace fsi::fluid;

// The assembled matrix is symmetric, with a positive diagonal that dominates its row
// (an M-matrix; strictly dominant in rows next to the free surface).
TEST(PressurePoisson, MatrixIsSymmetricDiagonallyDominant) {
  const double l0 = 0.01;
  fsi::Case c = test::hydrostatic(l0, 0.2, 0.2, 0.1);
  const Particles P = generate_particles(c);
  const Kernel wn(KernelKind::NonSingular, 2.1 * l0), wl(KernelKind::NonSingular, 3.1 * l0);
  std::vector<std::uint8_t> has(P.x.size());
  for (int i = 0; i < P.size(); ++i) has[i] = P.kind[i] != Kind::Dummy;
  NeighborList nl;
  nl.build(P.x, has, 3.2 * l0);
  std::vector<double> n, src(P.x.size(), 1.0);
  number_density(P.x, nl, wn, has, n);
  std::vector<std::uint8_t> s;
  detect_free_surface(P, P.x, nl, wn, lattice_constants(wn, l0).n0, l0, SurfaceParams{}, n, s);
  PressurePoisson ppe(LaplacianModel(wl, lattice_constants(wl, l0)), PpeParams{});
  ppe.assemble(P, P.x, nl, s, src);
  const Eigen::SparseMatrix<double> A = ppe.matrix();
  const Eigen::SparseMatrix<double> At = A.transpose();
  EXPECT_LT((A - At).norm(), 1e-12 * A.norm());
  int strict = 0;
  for (int r = 0; r < A.rows(); ++r) {
    double off = 0.0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, r); it; ++it)
      if (it.row() != r) off += std::abs(it.value());
    EXPECT_GT(A.coeff(r, r), 0.0);
    EXPECT_GE(A.coeff(r, r), off * (1 - 1e-12));
    strict += A.coeff(r, r) > off * (1 + 1e-9);
  }
  EXPECT_GT(strict, 0);
  EXPECT_EQ(ppe.rhs().size(), A.rows());
}

// KNOWN FAILURE (disabled): the one-step pressure is 13-15 % low near the bottom and negative
// in the second row below the surface; see fluid/README.md "Status".
TEST(PressurePoisson, StillColumnOneStep) {
  for (const char* pre : {"diagonal", "ichol", "none"}) {
    const double l0 = 0.0025, h = 0.1;
    fsi::Case c = test::hydrostatic(l0, 0.1, 0.15, h);
    c.fluid->ppe_preconditioner = pre;
    c.fluid->collision_coefficient = 0.0;
    MpsSolver s(c);
    s.step();
    const Particles& P = s.particles();
    const double rgh = c.fluid->density_kg_m3 * 9.81 * h;
    double worst = 0.0;
    for (int i = 0; i < P.size(); ++i) {
      if (P.kind[i] != Kind::Fluid || P.x[i].y() > 0.5 * h) continue;
      const double expect = c.fluid->density_kg_m3 * 9.81 * (h - P.x[i].y());
      worst = std::max(worst, std::abs(P.p[i] - expect));
    }
    EXPECT_LT(worst, 0.03 * rgh) << pre;
    EXPECT_GT(s.last_ppe().iterations, 0);
    EXPECT_LT(s.last_ppe().relative_residual, c.fluid->ppe_tolerance) << pre;
  }
}
