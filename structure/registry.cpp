#include "structure/registry.hpp"

#include "common/error.hpp"
#include "structure/corotational_solver.hpp"
#include "structure/modal_solver.hpp"
#include "structure/newmark_solver.hpp"

#include <functional>
#include <utility>

namespace fsi::structure {

namespace {

using Factory =
    std::function<std::unique_ptr<FrameSolver>(const FrameModel&, const StructureParams&)>;

const std::vector<std::pair<std::string, Factory>>& registry() {
  static const std::vector<std::pair<std::string, Factory>> r{
      {"beam-fem",
       [](const FrameModel& m, const StructureParams& p) {
         return std::make_unique<NewmarkSolver>(m, p);
       }},
      {"beam-corotational",
       [](const FrameModel& m, const StructureParams& p) {
         return std::make_unique<CorotationalSolver>(m, p);
       }},
      {"modal",
       [](const FrameModel& m, const StructureParams& p) {
         return std::make_unique<ModalSolver>(m, p);
       }},
  };
  return r;
}

}  // namespace

std::vector<std::string> structure_solver_names() {
  std::vector<std::string> names;
  for (const auto& [name, factory] : registry()) names.push_back(name);
  return names;
}

WindowLoad parse_window_load(const StructureParams& params, std::initializer_list<WindowLoad> supported) {
  if (params.window_load.empty()) return *supported.begin();
  std::string valid;
  for (const WindowLoad w : supported) {
    if (params.window_load == to_string(w)) return w;
    valid += (valid.empty() ? "" : ", ") + std::string(to_string(w));
  }
  FSI_FAIL("structure.window_load: \"" << params.window_load << "\" is not implemented by solver \""
                                        << params.solver << "\"; valid choices for it are: " << valid);
}

std::unique_ptr<FrameSolver> make_structure_solver(const std::string& name,
                                                   const FrameModel& model,
                                                   const StructureParams& params) {
  for (const auto& [n, factory] : registry())
    if (n == name) return factory(model, params);
  std::string valid;
  for (const auto& n : structure_solver_names()) valid += (valid.empty() ? "" : ", ") + n;
  FSI_FAIL("structure.solver: unknown solver \"" << name << "\"; valid choices are: " << valid);
}

}  // namespace fsi::structure
