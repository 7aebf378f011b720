#include "structure/corotational_solver.hpp"

#include "common/error.hpp"
#include "structure/saved_state.hpp"

#include <Eigen/SparseCholesky>
#include <cmath>
#include <limits>

namespace fsi::structure {

namespace {
constexpr double kCorotationalTag = 1003.0;  // first entry of a saved state
constexpr int kMaxNewton = 40;
constexpr double kNewtonTolerance = 1e-10;
constexpr double kHhtAlpha = -0.1;  // numerical dissipation of the stiff (axial) modes

/// Newton's stopping rule: the correction dn is below kNewtonTolerance of the displacement
/// `scale`, or it has stopped shrinking (quadratic convergence reached round-off) while below
/// 1e-9 of `floor_scale`.
bool newton_converged(double dn, double du_prev, double scale, double floor_scale) {
  return dn <= kNewtonTolerance * scale || (dn >= 0.5 * du_prev && dn <= 1e-9 * floor_scale);
}

/// An angle wrapped to (-pi, pi].
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

/// Local deformation (u_l, th1_l, th2_l), chord (c, s, l) of an element from its 6 global DOFs.
struct ElementState {
  double ul, th1, th2, c, s, l;
};

ElementState element_state(const FrameModel::Element& e, const Vec2& xa, const Vec2& xb, const Vec6& q) {
  // the reference chord from the same node positions, so that u = 0 is exactly unstrained
  const Vec2 d0 = xb - xa, d = (xb + Vec2(q[3], q[4])) - (xa + Vec2(q[0], q[1]));
  const double l0 = d0.norm(), c0 = d0.x() / l0, s0 = d0.y() / l0;
  ElementState st;
  st.l = d.norm();
  FSI_CHECK(st.l > 1e-12 * e.length, "beam-corotational: an element collapsed to zero length");
  st.c = d.x() / st.l;
  st.s = d.y() / st.l;
  // rotation of the chord from its reference direction
  const double alpha = std::atan2(c0 * st.s - s0 * st.c, c0 * st.c + s0 * st.s);
  st.ul = (st.l * st.l - l0 * l0) / (st.l + l0);
  st.th1 = wrap(q[2] - alpha);
  st.th2 = wrap(q[5] - alpha);
  return st;
}

/// The element's reduced DOF indices and its state at reduced displacement u.
ElementState element_state(const FrameModel& m, const FrameModel::Element& e, const Eigen::VectorXd& u,
                           std::array<int, 6>& dofs) {
  dofs = m.element_dofs(e);
  Vec6 q;
  for (int i = 0; i < 6; ++i) q[i] = dofs[i] >= 0 ? u[dofs[i]] : 0.0;
  return element_state(e, m.mesh().nodes[e.nodes[0]], m.mesh().nodes[e.nodes[1]], q);
}
}  // namespace

CorotationalSolver::CorotationalSolver(FrameModel model, const StructureParams& params)
    : FrameSolver(std::move(model)),
      c_(model_.rayleigh_damping(params.rayleigh_alpha1, params.rayleigh_alpha2)) {
  FSI_CHECK(params.integrator == "newmark", "structure.integrator: unknown integrator \""
                                                << params.integrator
                                                << "\" for beam-corotational; valid choices are: newmark");
  window_load_ = parse_window_load(params, {WindowLoad::Linear, WindowLoad::Constant});
  const int n = model_.dof_count();
  u_ = v_ = a_ = f_ = f_prev_ = Eigen::VectorXd::Zero(n);
  update_nodal_state();
}

void CorotationalSolver::internal_force(const Eigen::VectorXd& u, Eigen::VectorXd& f, SparseMatrix* tangent) const {
  const int n = model_.dof_count();
  f = Eigen::VectorXd::Zero(n);
  std::vector<Eigen::Triplet<double>> trip;
  if (tangent) trip.reserve(36 * model_.elements().size());
  std::array<int, 6> dofs;
  for (const auto& e : model_.elements()) {
    const ElementState st = element_state(model_, e, u, dofs);
    const FrameSection sec = model_.section(e.beam);
    const double L = e.length, ka = sec.ea_n / L, kb = sec.ei_n_m2 / L;
    const double N = ka * st.ul, M1 = kb * (4 * st.th1 + 2 * st.th2), M2 = kb * (2 * st.th1 + 4 * st.th2);
    Vec6 r, z;
    r << -st.c, -st.s, 0, st.c, st.s, 0;
    z << st.s, -st.c, 0, -st.s, st.c, 0;
    Eigen::Matrix<double, 3, 6> B;
    B.row(0) = r.transpose();
    B.row(1) = -z.transpose() / st.l;
    B.row(2) = -z.transpose() / st.l;
    B(1, 2) += 1.0;
    B(2, 5) += 1.0;
    const Vec6 fe = B.transpose() * Eigen::Vector3d(N, M1, M2);
    for (int i = 0; i < 6; ++i)
      if (dofs[i] >= 0) f[dofs[i]] += fe[i];
    if (!tangent) continue;
    Eigen::Matrix3d D;
    D << ka, 0, 0, 0, 4 * kb, 2 * kb, 0, 2 * kb, 4 * kb;
    const Mat6 ke = B.transpose() * D * B + (N / st.l) * z * z.transpose() +
                    ((M1 + M2) / (st.l * st.l)) * (r * z.transpose() + z * r.transpose());
    for (int i = 0; i < 6; ++i) {
      if (dofs[i] < 0) continue;
      for (int j = 0; j < 6; ++j)
        if (dofs[j] >= 0) trip.emplace_back(dofs[i], dofs[j], ke(i, j));
    }
  }
  if (tangent) {
    tangent->resize(n, n);
    tangent->setFromTriplets(trip.begin(), trip.end());
  }
}

void CorotationalSolver::set_loads(const Eigen::VectorXd& nodal_loads) { f_ = model_.reduce_loads(nodal_loads); }

void CorotationalSolver::set_initial_conditions(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0,
                                                const Eigen::VectorXd& f0) {
  u_ = model_.reduce_kinematics(u0);
  v_ = model_.reduce_kinematics(v0);
  f_ = f_prev_ = model_.reduce_loads(f0);
  Eigen::VectorXd fint;
  internal_force(u_, fint, nullptr);
  a_ = model_.solve_mass(f_ - c_ * v_ - fint);
  update_nodal_state();
}

void CorotationalSolver::solve_static(const Eigen::VectorXd& nodal_loads) {
  const Eigen::VectorXd target = model_.reduce_loads(nodal_loads);
  const int n = model_.dof_count();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n), fint;
  SparseMatrix kt;
  const int increments = 20;
  for (int inc = 1; inc <= increments; ++inc) {
    const Eigen::VectorXd f = target * (static_cast<double>(inc) / increments);
    bool converged = false;
    double du_prev = std::numeric_limits<double>::infinity();
    for (iterations_ = 1; iterations_ <= kMaxNewton && !converged; ++iterations_) {
      internal_force(u, fint, &kt);
      Eigen::SimplicialLDLT<SparseMatrix> solver(kt);
      FSI_CHECK(solver.info() == Eigen::Success,
                "structure: the tangent stiffness is singular (a mechanism?) in the static solve");
      const Eigen::VectorXd du = solver.solve(f - fint);
      u += du;
      const double dn = du.norm(), un = std::max(1e-300, u.norm());
      converged = newton_converged(dn, du_prev, un, un);
      du_prev = dn;
    }
    FSI_CHECK(converged, "beam-corotational: the static solve did not converge in load increment "
                             << inc << " of " << increments << " (" << kMaxNewton << " Newton iterations)");
  }
  u_ = u;
  v_.setZero();
  a_.setZero();
  f_ = f_prev_ = target;
  update_nodal_state();
}

void CorotationalSolver::advance(double dt) {
  FSI_CHECK(dt > 0.0 && std::isfinite(dt), "structure: time step must be > 0, got " << dt);
  if (model_.dof_count() == 0) return;
  if (window_load_ == WindowLoad::Constant) f_prev_ = f_;  // the load held over the step
  // HHT-alpha: M a1 + (1 + al) (C v1 + f(u1)) - al (C v0 + f(u0)) = (1 + al) f1 - al f0, with the
  // Newmark relations of beta = (1 - al)^2 / 4, gamma = (1 - 2 al) / 2.
  const double al = kHhtAlpha, beta = 0.25 * (1.0 - al) * (1.0 - al), gamma = 0.5 - al;
  const SparseMatrix& M = model_.mass();
  Eigen::VectorXd fint0;
  internal_force(u_, fint0, nullptr);
  const Eigen::VectorXd rhs_fixed = (1.0 + al) * f_ - al * f_prev_ + al * (c_ * v_ + fint0);
  const auto acc = [&](const Eigen::VectorXd& u) {
    return ((u - u_) - dt * v_ - dt * dt * (0.5 - beta) * a_) / (beta * dt * dt);
  };
  const auto vel = [&](const Eigen::VectorXd& a) { return v_ + dt * ((1.0 - gamma) * a_ + gamma * a); };
  Eigen::VectorXd u = u_ + dt * v_ + 0.5 * dt * dt * a_;  // predictor: a_{n+1} = a_n
  Eigen::VectorXd fint;
  SparseMatrix kt;
  // the scale of this step's displacement, for the convergence test
  const double scale = std::max({(u - u_).norm(), 1e-9 * std::max(1.0, u_.norm()), 1e-300});
  bool converged = false;
  double du_prev = std::numeric_limits<double>::infinity();
  for (iterations_ = 1; iterations_ <= kMaxNewton && !converged; ++iterations_) {
    const Eigen::VectorXd a = acc(u), v = vel(a);
    internal_force(u, fint, &kt);
    const Eigen::VectorXd res = rhs_fixed - M * a - (1.0 + al) * (c_ * v + fint);
    const SparseMatrix keff = (1.0 + al) * (kt + (gamma / (beta * dt)) * c_) + (1.0 / (beta * dt * dt)) * M;
    Eigen::SimplicialLDLT<SparseMatrix> solver(keff);
    FSI_CHECK(solver.info() == Eigen::Success,
              "beam-corotational: the effective tangent matrix is not factorizable (dt = " << dt << ")");
    const Eigen::VectorXd du = solver.solve(res);
    u += du;
    // against the step's displacement; the round-off floor against u itself
    const double dn = du.norm();
    converged = newton_converged(dn, du_prev, scale, std::max(scale, u.norm()));
    du_prev = dn;
  }
  FSI_CHECK(converged, "beam-corotational: Newton did not converge in " << kMaxNewton
                                                                       << " iterations (dt = " << dt << " s)");
  const Eigen::VectorXd a_new = acc(u);
  v_ = vel(a_new);
  u_ = u;
  a_ = a_new;
  f_prev_ = f_;
  update_nodal_state();
}

void CorotationalSolver::update_nodal_state() { model_.expand_state(u_, v_, a_, state_); }

double CorotationalSolver::energy() const {
  double strain = 0.0;
  std::array<int, 6> dofs;
  for (const auto& e : model_.elements()) {
    const ElementState st = element_state(model_, e, u_, dofs);
    const FrameSection sec = model_.section(e.beam);
    strain += 0.5 * sec.ea_n / e.length * st.ul * st.ul +
              sec.ei_n_m2 / e.length * (2 * st.th1 * st.th1 + 2 * st.th1 * st.th2 + 2 * st.th2 * st.th2);
  }
  return 0.5 * v_.dot(model_.mass() * v_) + strain;
}

std::vector<double> CorotationalSolver::save_state() const {
  return pack_state(kCorotationalTag, model_.dof_count(), {&u_, &v_, &a_, &f_, &f_prev_});
}

void CorotationalSolver::restore_state(const std::vector<double>& s) {
  unpack_state(s, kCorotationalTag, model_.dof_count(), {&u_, &v_, &a_, &f_, &f_prev_}, "beam-corotational");
  update_nodal_state();
}

}  // namespace fsi::structure
