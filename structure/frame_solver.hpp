#pragma once
// What the frame solvers of this library add to fsi::StructureSolver: access to their model,
// initial conditions, and a static solve. make_structure_solver() (registry.hpp) returns one.

#include "common/structure_interface.hpp"
#include "structure/frame_model.hpp"

#include <Eigen/Core>
#include <initializer_list>
#include <string>
#include <utility>

namespace fsi::structure {

/// structure.window_load as the solver's WindowLoad (empty: the first of `supported`, the
/// solver's default); throws fsi::Error naming the key when the solver does not implement it.
WindowLoad parse_window_load(const StructureParams& params, std::initializer_list<WindowLoad> supported);

class FrameSolver : public StructureSolver {
public:
  const StructureMesh& mesh() const final { return model_.mesh(); }
  const NodalState& state() const final { return state_; }
  /// The model the solver was built from (its own copy).
  const FrameModel& model() const { return model_; }
  /// Starts from nodal displacement u0 and velocity v0 with nodal load f0 acting at t = 0 (it
  /// stays the load until the next set_loads()). The initial acceleration is consistent:
  /// M a0 = f0 - C v0 - K u0. All vectors have size 3 * nodes; values on supported DOFs are
  /// ignored. Without this call the solver starts at rest, unloaded, a0 = 0.
  virtual void set_initial_conditions(const Eigen::VectorXd& u0, const Eigen::VectorXd& v0,
                                      const Eigen::VectorXd& f0) = 0;
  /// Replaces the state by the static equilibrium under nodal loads f (K u = f, v = a = 0;
  /// f stays the load). Throws fsi::Error for a mechanism.
  virtual void solve_static(const Eigen::VectorXd& nodal_loads) = 0;

protected:
  explicit FrameSolver(FrameModel model) : model_(std::move(model)) {}

  FrameModel model_;
  NodalState state_;  // nodal fields of the current state, from the solver's own unknowns
};

}  // namespace fsi::structure
