#include "structure/static_analysis.hpp"

#include "common/error.hpp"

#include <Eigen/SparseCholesky>

namespace fsi::structure {

Eigen::VectorXd solve_static(const FrameModel& model, const Eigen::VectorXd& nodal_loads) {
  const Eigen::VectorXd f = model.reduce_loads(nodal_loads);
  if (model.dof_count() == 0) return model.expand(f);
  Eigen::SimplicialLDLT<SparseMatrix> ldlt(model.stiffness());
  const double dmax = ldlt.info() == Eigen::Success ? ldlt.vectorD().cwiseAbs().maxCoeff() : 0.0;
  const bool singular = ldlt.info() != Eigen::Success ||
                        ldlt.vectorD().cwiseAbs().minCoeff() <= 1e-12 * dmax;
  FSI_CHECK(!singular, "structure: the frame is a mechanism (singular stiffness), a static "
                       "solution does not exist; add supports or replace a hinge by a rigid joint");
  return model.expand(ldlt.solve(f));
}

}  // namespace fsi::structure
