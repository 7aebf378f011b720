#pragma once
// What fsi-structure writes to structure.h5, shared by standalone and coupled runs: the mesh,
// displacement probes (outward-normal displacement at an arc-length fraction of a beam, every
// step), the structural energy, and deformed-shape snapshots with an XDMF sidecar.

#include "common/case.hpp"
#include "common/results.hpp"
#include "common/structure_interface.hpp"
#include "structure/frame_model.hpp"

#include <limits>
#include <string>
#include <vector>

namespace fsi::structure {

class StructureOutput {
public:
  /// `resume_at_s` >= 0: continue the existing file of a run restored from a checkpoint at that
  /// time (later samples are dropped and written again).
  StructureOutput(const std::string& path, const Case& scene, const FrameModel& model,
                  double resume_at_s = -1.0);
  /// Samples every probe, the energy and the work done on the beams by their own loads (weight,
  /// the tank's motion, prescribed pressures; coupled runs: not the fluid's, which coupling.h5
  /// has) at time t [s]; NaN where it is not tracked.
  void sample(double t, const NodalState& state, double energy_j,
              double external_work_j = std::numeric_limits<double>::quiet_NaN());
  /// Writes a deformed-shape snapshot and flushes the file.
  void snapshot(double t, const NodalState& state);
  /// Outward-normal displacement [m] of each probe for `state`, in case order.
  std::vector<std::pair<std::string, double>> probe_values(const NodalState& state) const;
  ResultsFile& file() { return out_; }

private:
  struct Probe {
    std::string name;
    int handle, beam;
    double s;
    Vec2 normal;
  };
  const FrameModel& model_;
  ResultsFile out_;
  std::vector<Probe> probes_;
  int energy_ = -1;
};

}  // namespace fsi::structure
