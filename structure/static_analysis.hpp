#pragma once
// Linear static analysis of a FrameModel: K u = f on the reduced DOFs (sparse LDL^T).

#include "structure/frame_model.hpp"

#include <Eigen/Core>

namespace fsi::structure {

/// Nodal displacements [m, m, rad] (size model.nodal_size()) under nodal loads [N, N, N m].
/// Throws fsi::Error if the frame is a mechanism (K singular: missing supports, a hinge chain),
/// detected from a vanishing LDL^T pivot (|d_i| <= 1e-12 max |d|).
Eigen::VectorXd solve_static(const FrameModel& model, const Eigen::VectorXd& nodal_loads);

}  // namespace fsi::structure
