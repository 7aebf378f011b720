#pragma once
// Solver "modal": modal superposition of the first N modes (N = StructureParams.modes) of a
// FrameModel (modal_analysis.hpp). With mass-normalised shapes Phi, u = Phi q and each modal
// coordinate obeys
//   q_i'' + 2 zeta_i omega_i q_i' + omega_i^2 q_i = g_i = phi_i^T f,
//   2 zeta_i omega_i = alpha1 + alpha2 omega_i^2   (Rayleigh: zeta_i = alpha1/(2 w_i) + alpha2 w_i/2).
// Time integration is EXACT for a load held constant over the step (the window load set by
// set_loads(), i.e. a zero-order hold, as in Eq. (1) of the reference paper): the 2x2 modal
// state advances by exp(A dt) and the load by int_0^dt exp(A s) ds, both taken from the
// exponential of the augmented 3x3 matrix [[0, 1, 0], [-w^2, -c, 1], [0, 0, 0]] (Pade
// scaling-and-squaring; Eigen unsupported MatrixFunctions), once per distinct dt. This covers
// under-, critically and over-damped modes and rigid-body modes (w = 0) alike, with no
// period error at any dt; the only approximations are the truncation to N modes and the held load.
// Output: u = Phi q, v = Phi q', a = Phi q'' with q'' = g - c q' - w^2 q (truncated fields).

#include "structure/frame_solver.hpp"
#include "structure/modal_analysis.hpp"

#include <Eigen/Core>
#include <vector>

namespace fsi::structure {

class ModalSolver final : public FrameSolver {
public:
  /// Computes the first params.modes modes (all if fewer DOFs). Throws fsi::Error if modes < 1.
  ModalSolver(FrameModel model, const StructureParams& params);

  std::string name() const override { return "modal"; }
  void set_loads(const Eigen::VectorXd& nodal_loads) override;
  /// Constant: the exact integration holds each load over its step (header).
  WindowLoad window_load() const override { return WindowLoad::Constant; }
  void advance(double dt_s) override;
  std::vector<double> save_state() const override;
  void restore_state(const std::vector<double>& saved) override;
  /// Energy of the modal field: sum_i 1/2 (q_i'^2 + w_i^2 q_i^2) [J], equal to
  /// 1/2 v^T M v + 1/2 u^T K u of the truncated fields.
  double energy() const override;

  /// u0 and v0 are projected on the kept modes (q = Phi^T M u0).
  void set_initial_conditions(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0,
                              const Eigen::VectorXd& f0) override;
  /// Static response of the kept modes, q_i = g_i / w_i^2. Throws for rigid-body modes.
  void solve_static(const Eigen::VectorXd& nodal_loads) override;

  const Modes& modes() const { return modes_; }
  /// Modal damping ratios zeta_i (infinite for rigid-body modes with alpha1 > 0).
  Eigen::VectorXd damping_ratios() const;

private:
  void update_nodal_state();

  Modes modes_;
  Eigen::VectorXd c_, k_;       // per mode: 2 zeta w, w^2
  Eigen::VectorXd q_, qd_, g_;  // modal displacement, velocity, load
  double factored_dt_ = 0.0;
  std::vector<Eigen::Matrix<double, 2, 3>> step_;  // per mode: [exp(A dt) | load column]
};

}  // namespace fsi::structure
