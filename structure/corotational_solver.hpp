#pragma once
// Solver "beam-corotational": the frame of a FrameModel with large displacements and rotations
// (small strains), for walls that swing far, such as the rubber gate of Antoci et al. (2007)
// whose tip moves 0.6-0.85 of its length.
//
// Element: the 2D co-rotational Euler-Bernoulli beam (Crisfield 1991, Non-linear Finite Element
// Analysis of Solids and Structures, vol. 1, Sec. 7.3; Battini 2002, Co-rotational beam elements
// in instability problems, KTH, paper I). Each element carries a frame that follows the chord
// of its deformed nodes; relative to it the deformation is small and linear:
//   u_l = (l^2 - L^2) / (l + L),   th1_l = th1 - alpha,   th2_l = th2 - alpha,
// alpha the chord's rotation from its reference direction (both wrapped to (-pi, pi]), with
//   N = EA/L u_l,   M1 = EI/L (4 th1_l + 2 th2_l),   M2 = EI/L (2 th1_l + 4 th2_l).
// Global internal force f = B^T (N, M1, M2) and tangent
//   K_t = B^T D B + N/l z z^T + (M1 + M2)/l^2 (r z^T + z r^T),
//   r = (-c, -s, 0, c, s, 0),  z = (s, -c, 0, -s, c, 0),  B = [r^T; e3^T - z^T/l; e6^T - z^T/l],
// (c, s) the current chord direction, l its length. For small displacements it is the linear
// frame element of frame_element.hpp exactly (to first order).
//
// Time integration: the HHT-alpha method (Hilber, Hughes & Taylor 1977, Earthquake Eng. Struct.
// Dyn. 5), alpha = -0.1, on M a + C v + f(u) = f_ext: the trapezoidal rule of beam-fem is not
// unconditionally stable for nonlinear elastodynamics (Simo & Tarnow 1992) and the axial modes
// of short elements are stiff (omega dt ~ 10 on the rubber gate); alpha damps them and leaves
// the low modes nearly undamped (second order accurate). Each step: Newton iterations on
// ((1 + alpha)(K_t + gamma/(beta dt) C) + M/(beta dt^2)) du = residual until the
// correction is below 1e-10 of the step's displacement (or has stopped shrinking at round-off;
// at most 40 iterations, else
// fsi::Error). Mass: the consistent mass of the reference configuration (exact for rigid
// translations; the rotated distribution of the transverse terms is neglected, as in many
// co-rotational dynamic codes). Damping: Rayleigh C = alpha1 M + alpha2 K_0 (the linear K).
// Loads are nodal forces in fixed global directions (the coupler turns pressure loads with the
// deformed wall: coupling.loads, docs/case-format.md).
#include "structure/frame_solver.hpp"

namespace fsi::structure {

class CorotationalSolver final : public FrameSolver {
public:
  CorotationalSolver(FrameModel model, const StructureParams& params);
  std::string name() const override { return "beam-corotational"; }
  void set_loads(const Eigen::VectorXd& nodal_loads) override;
  /// structure.window_load; "constant" sets the step's f_n to f_{n+1} in the HHT equation.
  WindowLoad window_load() const override { return window_load_; }
  void advance(double dt_s) override;
  std::vector<double> save_state() const override;
  void restore_state(const std::vector<double>& saved) override;
  /// 1/2 v^T M v + the elements' strain energy [J] (per the beam width).
  double energy() const override;
  void set_initial_conditions(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0,
                              const Eigen::VectorXd& f0) override;
  /// Static equilibrium f(u) = nodal_loads by Newton iterations in load increments.
  void solve_static(const Eigen::VectorXd& nodal_loads) override;

  /// Internal force f(u) and tangent K_t(u) on the reduced DOFs at reduced displacement u.
  void internal_force(const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* tangent) const;
  /// Newton iterations of the last advance() or solve_static() increment.
  int last_iterations() const { return iterations_; }

private:
  void update_nodal_state();
  SparseMatrix c_;
  Eigen::VectorXd u_, v_, a_, f_, f_prev_;  // reduced; f_prev_ the load at the step start
  WindowLoad window_load_ = WindowLoad::Linear;
  int iterations_ = 0;
};

}  // namespace fsi::structure
