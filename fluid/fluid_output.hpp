#pragma once
// What fsi-fluid writes to fluid.h5, shared by standalone and coupled runs: pressure probes
// (/probes/<name>/time, /probes/<name>/pressure [Pa], every fluid step), the fluid's energy
// (/probes/energy/{kinetic,potential} [J/m] at each output) and particle snapshots (position,
// velocity, pressure, kind, free-surface flag) with an XDMF sidecar for ParaView.

#include "common/case.hpp"
#include "common/results.hpp"
#include "fluid/mps_solver.hpp"

#include <string>

namespace fsi::fluid {

class FluidOutput {
public:
  /// `resume`: continue the existing file of a run restored from a checkpoint at the solver's
  /// current time (later samples are dropped and written again).
  FluidOutput(const std::string& path, const Case& scene, const MpsSolver& solver, bool resume = false);
  /// Samples every pressure probe at the solver's current time.
  void sample_probes();
  /// Writes a snapshot and the energies at the current time, then flushes the file.
  void snapshot();
  /// Kinetic and potential energy of the fluid particles per metre of width [J/m].
  std::pair<double, double> energies() const;
  ResultsFile& file() { return out_; }

private:
  const Case& scene_;
  const MpsSolver& solver_;
  ResultsFile out_;
  std::vector<int> probe_handles_;
  int energy_ = -1;
  bool elastic_ = false;  ///< coupled scene: the energy probe also holds elastic_work
};

}  // namespace fsi::fluid
