#pragma once
// fsi-structure as a coupling participant (`fsi-structure couple`): announces its mesh, then per
// window receives nodal loads, advances dt_s = k dt_f and returns nodal kinematics, writing
// structure.h5 (probes every window, snapshots at the output interval) as it goes.

#include <string>
#include <vector>

namespace fsi::structure {

/// Runs until the coupler says Stop; returns the exit code. Throws fsi::Error on failure
/// (after telling the coupler with a Failed message when the link is up).
/// `keys`: the coupling.curve_keys folder the coupler passes with --keys ("" none).
int run_participant(const std::string& case_path, const std::string& out_dir,
                    const std::string& endpoint, const std::vector<std::string>& overrides,
                    const std::string& keys = "");

}  // namespace fsi::structure
