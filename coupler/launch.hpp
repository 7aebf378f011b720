#pragma once
// The launcher behind `./fsi run`: reads and validates the scene, prepares the results folder
// (an existing one is moved aside, never overwritten), prints the active effects and
// processes, and starts only the processes the scene needs. A single-solver scene replaces the
// launcher by that solver (exec), so a structure-only scene runs fsi-structure alone.

#include "common/case.hpp"

#include <string>
#include <vector>

namespace fsi {

struct LaunchOptions {
  std::string case_path;
  std::string out_dir;
  std::vector<std::string> overrides;  ///< "KEY=VALUE"
  /// Continue the run in this results folder from its latest checkpoint (case and overrides
  /// from its launch.toml; the case must not have changed since).
  std::string resume_dir;
};

/// Prepares `out_dir` for a new run: a folder that already holds files is renamed to
/// "<out_dir>.<timestamp>" (reported), then created afresh and checked writable.
/// Returns the path the previous results were moved to, or "".
std::string prepare_results_dir(const std::string& out_dir);

/// Runs the scene; returns the exit code (only returns when it could not exec a solver).
int launch(const LaunchOptions& options);

}  // namespace fsi
