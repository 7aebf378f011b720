#pragma once
// The reference paper's k-step weak (explicit, staggered) coupling, run by fsi-coupler
// ("Coupling strategy", steps 1-4 of Zhang, Chen & Wan). Per window n of k fluid steps
// (dt_s = k dt_f):
//   1. the coupler maps the structure's nodal kinematics at t_n (y_n, y'_n, y''_n) to the
//      structural particles and sends them to the fluid;
//   2. the fluid advances k steps, moving the structural particles every fluid step with Eq. (2)
//      (y'_{n+i} = y'_{n+i-1} + y''_{n+i-1} dt_f), and returns the window-mean interface
//      pressures of Eq. (1);
//   3. the coupler maps them to consistent nodal loads (interface_mapping.hpp), the structure
//      advances dt_s and returns y_{n+k} and its rates for the next window.
// coupling.h5 records per window: time, net interface force on each side, the work done across
// the interface, and the exchange latency (round trip minus the participant's compute time).
// Checkpoints (time.checkpoint_interval, issue 7): at the start of every N-th window the coupler
// asks the fluid, then the structure, to save their state (Checkpoint -> CheckpointDone), saves
// its own and then names the window in checkpoint/latest; a resumed run (options.resume)
// announces that window in the Welcome and continues from it (common/checkpoint.hpp).

#include "common/case.hpp"

#include <string>
#include <vector>

namespace fsi::coupling {

struct CoupledRunOptions {
  std::string case_path;
  std::string out_dir;
  std::vector<std::string> overrides;
  std::string bin_dir;  ///< where fsi-fluid and fsi-structure are
  bool resume = false;  ///< continue the run in out_dir from its latest checkpoint
};

/// Starts the participants, runs the schedule to time.end and stops everything. Returns the
/// exit code (0 completed); on failure the others are stopped within a few seconds,
/// summary.json says which process failed and when, and files written so far stay readable.
int run_weak_coupling(const Case& scene, const CoupledRunOptions& options);

}  // namespace fsi::coupling
