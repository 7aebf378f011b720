#include "structure/structure_output.hpp"

#include "common/error.hpp"

namespace fsi::structure {

StructureOutput::StructureOutput(const std::string& path, const Case& scene,
                                 const FrameModel& model, double resume_at_s)
    : model_(model),
      out_(resume_at_s >= 0.0 ? ResultsFile(path, scene, "structure", resume_at_s)
                              : ResultsFile(path, scene, "structure")) {
  const auto& mesh = model.mesh();
  std::vector<double> nodes, elements;
  for (const auto& x : mesh.nodes) nodes.insert(nodes.end(), {x.x(), x.y()});
  for (const auto& e : mesh.elements) elements.insert(elements.end(), {double(e[0]), double(e[1])});
  out_.write_array("/mesh/nodes", nodes, mesh.nodes.size(), 2, "m");
  out_.write_array("/mesh/elements", elements, mesh.elements.size(), 2, "1");
  for (const auto& p : scene.probes) {
    if (p.kind != "displacement") continue;  // pressure probes belong to the fluid
    const int b = model.beam_index(p.beam);
    probes_.push_back({p.name, out_.add_probe(p.name, {{"displacement", "m"}}), b, p.s,
                       scene.beams[b].outward_normal()});
  }
  energy_ = out_.add_probe("energy", {{"energy", "J"}, {"external_work", "J"}});
  out_.define_snapshots(mesh.node_count(),
                        {{"displacement", "m", 3}, {"velocity", "m/s", 3}, {"rotation", "rad", 1}},
                        mesh.elements);
}

std::vector<std::pair<std::string, double>>
StructureOutput::probe_values(const NodalState& st) const {
  std::vector<std::pair<std::string, double>> v;
  for (const auto& p : probes_)
    v.emplace_back(p.name, model_.displacement_at(st.displacement, p.beam, p.s).dot(p.normal));
  return v;
}

void StructureOutput::sample(double t, const NodalState& st, double energy_j, double external_work_j) {
  for (const auto& p : probes_)
    out_.record(p.handle, t, {model_.displacement_at(st.displacement, p.beam, p.s).dot(p.normal)});
  out_.record(energy_, t, {energy_j, external_work_j});
}

void StructureOutput::snapshot(double t, const NodalState& st) {
  const auto& mesh = model_.mesh();
  const auto n = mesh.nodes.size();
  // Field by field, in define_snapshots' order: displacement, velocity, rotation.
  out_.write_snapshot(t, [&](int field, double* out) {
    for (std::size_t i = 0; i < n; ++i) {
      if (field == 2) {
        out[i] = st.displacement[3 * i + 2];
        continue;
      }
      for (int c = 0; c < 2; ++c)
        out[3 * i + c] = field < 0   ? mesh.nodes[i][c] + st.displacement[3 * i + c]
                         : field == 0 ? st.displacement[3 * i + c]
                                      : st.velocity[3 * i + c];
    }
  });
  out_.flush();
}

}  // namespace fsi::structure
