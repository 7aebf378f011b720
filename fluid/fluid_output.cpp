#include "fluid/fluid_output.hpp"

namespace fsi::fluid {

FluidOutput::FluidOutput(const std::string& path, const Case& scene, const MpsSolver& solver, bool resume)
    : scene_(scene),
      solver_(solver),
      out_(resume ? ResultsFile(path, scene, "fluid", solver.time()) : ResultsFile(path, scene, "fluid")) {
  for (const auto& p : solver.probes()) probe_handles_.push_back(out_.add_probe(p.name(), {{"pressure", "Pa"}}));
  // elastic_work only in coupled scenes: a rigid-wall run's file is as before session 9
  elastic_ = scene.coupled();
  std::vector<ResultsFile::Quantity> energy = {{"kinetic", "J/m"}, {"potential", "J/m"}, {"wall_work", "J/m"}};
  if (elastic_) energy.push_back({"elastic_work", "J/m"});
  energy_ = out_.add_probe("energy", energy);
  out_.define_snapshots(solver.particles().size(), {{"velocity", "m/s", 3},
                                                   {"pressure", "Pa", 1},
                                                   {"kind", "0 fluid, 1 wall, 2 dummy", 1},
                                                   {"free_surface", "1", 1},
                                                   {"id", "generation index (slots are reordered)", 1}});
}

void FluidOutput::sample_probes() {
  if (probe_handles_.empty()) return;
  const auto values = solver_.sample_probes();
  for (std::size_t i = 0; i < probe_handles_.size(); ++i)
    out_.record(probe_handles_[i], solver_.time(), {values[i]});
}

std::pair<double, double> FluidOutput::energies() const {
  const auto& P = solver_.particles();
  const double m = scene_.fluid->density_kg_m3 * solver_.l0() * solver_.l0();  // per metre
  double kin = 0.0, pot = 0.0;
  for (int i = 0; i < P.size(); ++i) {
    if (!P.is_fluid(i)) continue;
    kin += 0.5 * m * P.v[i].squaredNorm();
    pot -= m * scene_.gravity.dot(P.x[i]);
  }
  return {kin, pot};
}

void FluidOutput::snapshot() {
  const auto& P = solver_.particles();
  const std::size_t n = static_cast<std::size_t>(P.size());
  std::vector<double> pos(2 * n), vel(3 * n, 0.0), kind(n), surface(n), id(n);
  for (std::size_t i = 0; i < n; ++i) {
    pos[2 * i] = P.x[i].x();
    pos[2 * i + 1] = P.x[i].y();
    vel[3 * i] = P.v[i].x();
    vel[3 * i + 1] = P.v[i].y();
    kind[i] = static_cast<double>(P.kind[i]);
    surface[i] = P.surface[i];
    id[i] = P.id[i];
  }
  out_.write_snapshot(solver_.time(), pos, {vel.data(), P.p.data(), kind.data(), surface.data(), id.data()});
  const auto [kin, pot] = energies();
  std::vector<double> energy = {kin, pot, solver_.wall_work()};
  if (elastic_) energy.push_back(solver_.elastic_work());
  out_.record(energy_, solver_.time(), energy);
  out_.flush();
}

}  // namespace fsi::fluid
