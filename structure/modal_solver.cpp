#include "structure/modal_solver.hpp"

#include "common/error.hpp"
#include "structure/saved_state.hpp"

#include <cmath>
#include <limits>
#include <unsupported/Eigen/MatrixFunctions>

namespace fsi::structure {

namespace {
constexpr double kModalTag = 1002.0;  // first entry of a saved state
}

ModalSolver::ModalSolver(FrameModel model, const StructureParams& params)
    : FrameSolver(std::move(model)) {
  FSI_CHECK(params.modes >= 1, "structure.modes must be >= 1 for the modal solver, got "
                                   << params.modes);
  parse_window_load(params, {WindowLoad::Constant});
  modes_ = compute_modes(model_, params.modes);
  const int n = modes_.count();
  k_ = modes_.omega_rad_s.array().square();
  c_ = params.rayleigh_alpha1 + params.rayleigh_alpha2 * k_.array();
  q_ = qd_ = g_ = Eigen::VectorXd::Zero(n);
  update_nodal_state();
}

Eigen::VectorXd ModalSolver::damping_ratios() const {
  Eigen::VectorXd z(modes_.count());
  for (int i = 0; i < modes_.count(); ++i)
    z(i) = modes_.omega_rad_s(i) > 0 ? c_(i) / (2.0 * modes_.omega_rad_s(i))
                                     : (c_(i) > 0 ? std::numeric_limits<double>::infinity() : 0.0);
  return z;
}

void ModalSolver::set_loads(const Eigen::VectorXd& nodal_loads) {
  g_ = modes_.shapes.transpose() * model_.reduce_loads(nodal_loads);
}

void ModalSolver::set_initial_conditions(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0,
                                         const Eigen::VectorXd& f0) {
  const Eigen::MatrixXd mphi = model_.mass() * modes_.shapes;
  q_ = mphi.transpose() * model_.reduce_kinematics(u0);
  qd_ = mphi.transpose() * model_.reduce_kinematics(v0);
  set_loads(f0);
  update_nodal_state();
}

void ModalSolver::solve_static(const Eigen::VectorXd& nodal_loads) {
  FSI_CHECK(modes_.rigid_body_modes == 0,
            "structure: the frame is a mechanism (" << modes_.rigid_body_modes
                                                    << " rigid-body modes), a static solution "
                                                       "does not exist; add supports");
  set_loads(nodal_loads);
  q_ = g_.cwiseQuotient(k_);
  qd_.setZero();
  update_nodal_state();
}

void ModalSolver::advance(double dt) {
  FSI_CHECK(dt > 0.0 && std::isfinite(dt), "structure: time step must be > 0, got " << dt);
  const int n = modes_.count();
  if (dt != factored_dt_) {
    step_.resize(n);
    for (int i = 0; i < n; ++i) {
      // Scale the displacement by s = max(w, 1/dt) so the matrix exponentiated has a norm of
      // order w dt rather than w^2 dt (accuracy of scaling-and-squaring for stiff modes).
      const double w = modes_.omega_rad_s(i);
      const double s = std::max(w, 1.0 / dt);
      Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
      a(0, 1) = s;
      a(1, 0) = -k_(i) / s;
      a(1, 1) = -c_(i);
      a(1, 2) = 1.0;
      const Eigen::Matrix3d e = (a * dt).exp();
      // Undo the scaling: x = (q, q', g) = S^-1 y with S = diag(s, 1, 1).
      Eigen::Matrix<double, 2, 3> m;
      m << e(0, 0), e(0, 1) / s, e(0, 2) / s, e(1, 0) * s, e(1, 1), e(1, 2);
      step_[i] = m;
    }
    factored_dt_ = dt;
  }
  for (int i = 0; i < n; ++i) {
    const auto& m = step_[i];
    const double q = m(0, 0) * q_(i) + m(0, 1) * qd_(i) + m(0, 2) * g_(i);
    const double qd = m(1, 0) * q_(i) + m(1, 1) * qd_(i) + m(1, 2) * g_(i);
    q_(i) = q;
    qd_(i) = qd;
  }
  update_nodal_state();
}

void ModalSolver::update_nodal_state() {
  const Eigen::VectorXd qdd = g_ - c_.cwiseProduct(qd_) - k_.cwiseProduct(q_);
  model_.expand_state(modes_.shapes * q_, modes_.shapes * qd_, modes_.shapes * qdd, state_);
}

double ModalSolver::energy() const {
  return 0.5 * (qd_.squaredNorm() + k_.dot(q_.cwiseAbs2()));
}

std::vector<double> ModalSolver::save_state() const { return pack_state(kModalTag, modes_.count(), {&q_, &qd_, &g_}); }

void ModalSolver::restore_state(const std::vector<double>& s) {
  unpack_state(s, kModalTag, modes_.count(), {&q_, &qd_, &g_}, "modal");
  update_nodal_state();
}

}  // namespace fsi::structure
