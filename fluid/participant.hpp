#pragma once
// fsi-fluid as a coupling participant (`fsi-fluid couple`): announces its structural particles
// (wall and dummy particles of elastic beams), then per window of k steps receives their
// kinematics at the window start, moves them every fluid step with the reference paper's Eq. (2)
// (v_{n+i} = v_{n+i-1} + a_n dt_f, d_{n+i} = d_{n+i-1} + v_{n+i} dt_f; a is the window-start
// acceleration, the only one known inside a window) and returns the window-mean pressures of
// Eq. (1). Writes fluid.h5 as a standalone run does.

#include <string>
#include <vector>

namespace fsi::fluid {

/// `keys`: the coupling.curve_keys folder the coupler passes with --keys ("" none).
int run_participant(const std::string& case_path, const std::string& out_dir,
                    const std::string& endpoint, const std::vector<std::string>& overrides,
                    const std::string& keys = "");

}  // namespace fsi::fluid
