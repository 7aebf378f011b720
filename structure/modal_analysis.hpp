#pragma once
// Natural frequencies and mass-normalised mode shapes of a FrameModel: the generalized
// symmetric eigenproblem K phi = omega^2 M phi on the reduced DOFs, solved densely
// (Cholesky of the consistent mass M, which is positive definite for any mesh, then a symmetric
// eigensolver; Eigen::GeneralizedSelfAdjointEigenSolver). Cost O(n^3): about 0.1 s for the
// reference roof (690 DOFs); refused above kMaxDenseDofs.
//
// Rigid-body (free-free or mechanism) modes come out with eigenvalues ~ 0 up to round-off
// (|lambda| <= eps * lambda_max); they are reported with omega = 0 exactly and counted in
// rigid_body_modes, so callers (modal damping, periods) can treat them apart.

#include "structure/frame_model.hpp"

#include <Eigen/Core>

namespace fsi::structure {

struct Modes {
  Eigen::VectorXd omega_rad_s;   ///< circular frequencies [rad/s], ascending
  Eigen::VectorXd frequency_hz;  ///< omega / (2 pi) [Hz]
  Eigen::MatrixXd shapes;        ///< reduced DOFs x modes, Phi^T M Phi = I, Phi^T K Phi = diag(omega^2)
  int rigid_body_modes = 0;      ///< leading modes with omega == 0
  int count() const { return static_cast<int>(omega_rad_s.size()); }
  /// Mode shapes in the nodal layout (3 values per node x modes).
  Eigen::MatrixXd nodal_shapes(const FrameModel& model) const;
};

constexpr int kMaxDenseDofs = 4000;

/// The `count` lowest modes (all of them if count <= 0 or count > dof_count()).
/// Throws fsi::Error if the model has more than kMaxDenseDofs DOFs or no free DOF.
Modes compute_modes(const FrameModel& model, int count);

/// Fraction of a mode's kinetic energy (phi^T M phi) carried by motion along a beam's axis,
/// 0 for pure bending of a straight beam, 1 for a pure axial mode: tells bending from axial
/// modes. `beam` is used for the axis direction; the whole mode is measured.
double axial_fraction(const FrameModel& model, const Eigen::VectorXd& reduced_shape, int beam);

/// The same for a whole frame: each node's motion is measured along the axis of its own beam
/// (a node shared by two beams at a joint: the first element's that lists it), so the roof's
/// bending in a tank frame is bending, not motion along a lateral wall's axis.
double axial_fraction(const FrameModel& model, const Eigen::VectorXd& reduced_shape);

}  // namespace fsi::structure
