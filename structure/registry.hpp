#pragma once
// The one place where structural solvers are named. Names are lowercase, as in the case file's
// structure.solver: "beam-fem" (newmark_solver.hpp), "modal" (modal_solver.hpp).

#include "common/case.hpp"
#include "structure/frame_solver.hpp"

#include <memory>
#include <string>
#include <vector>

namespace fsi::structure {

/// The valid solver names, in registry order.
std::vector<std::string> structure_solver_names();

/// A new solver of the given name on a copy of `model`. The result converts to
/// std::unique_ptr<fsi::StructureSolver>. Throws fsi::Error for an unknown name:
///   structure.solver: unknown solver "NAME"; valid choices are: beam-fem, modal
std::unique_ptr<FrameSolver> make_structure_solver(const std::string& name,
                                                   const FrameModel& model,
                                                   const StructureParams& params);

}  // namespace fsi::structure
