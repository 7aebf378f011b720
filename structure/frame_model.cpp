#include "structure/frame_model.hpp"

#include <functional>

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>

#include "common/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>

namespace fsi::structure {

namespace {

/// Union-find over beam-end slots (slot = 2 * beam + end, end 0 = start, 1 = end).
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int i) { return parent[i] == i ? i : parent[i] = find(parent[i]); }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

Vec2 slot_position(const BeamSpec& b, int end) { return end == 0 ? b.start : b.end; }

void validate_beam(const BeamSpec& b) {
  const std::string who = "beam \"" + b.name + "\": ";
  FSI_CHECK(b.elements >= 1, who << "elements must be >= 1, got " << b.elements);
  FSI_CHECK(b.length() > 0.0, who << "start and end coincide (length 0); give distinct points");
  FSI_CHECK(b.thickness_m > 0.0, who << "thickness must be > 0, got " << b.thickness_m);
  FSI_CHECK(b.width_m > 0.0, who << "width must be > 0, got " << b.width_m);
  FSI_CHECK(b.youngs_modulus_pa > 0.0,
            who << "youngs_modulus must be > 0, got " << b.youngs_modulus_pa);
  FSI_CHECK(b.density_kg_m3 > 0.0, who << "density must be > 0, got " << b.density_kg_m3);
}

}  // namespace

FrameModel::FrameModel(std::vector<BeamSpec> beams, std::vector<JointSpec> joints)
    : beams_(std::move(beams)) {
  FSI_CHECK(!beams_.empty(), "structure: the frame model needs at least one [[beam]]");
  for (const auto& b : beams_) validate_beam(b);
  for (std::size_t i = 0; i < beams_.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      FSI_CHECK(beams_[i].name != beams_[j].name,
                "two beams are named \"" << beams_[i].name << "\"; beam names must be unique");
  build_nodes(joints);
  assemble();
}

int FrameModel::beam_index(const std::string& name) const {
  std::string names;
  for (std::size_t i = 0; i < beams_.size(); ++i) {
    if (beams_[i].name == name) return static_cast<int>(i);
    names += (i ? ", " : "") + beams_[i].name;
  }
  FSI_FAIL("unknown beam \"" << name << "\"; the beams are: " << names);
}

FrameSection FrameModel::section(int beam) const {
  const BeamSpec& b = beams_.at(beam);
  return {b.youngs_modulus_pa * b.area(), b.youngs_modulus_pa * b.inertia(), b.mass_per_length()};
}

void FrameModel::build_nodes(const std::vector<JointSpec>& joints) {
  const int nb = static_cast<int>(beams_.size());
  UnionFind rigid(2 * nb), translation(2 * nb);
  for (const auto& j : joints) {
    auto find = [&](const std::string& name) {
      for (int i = 0; i < nb; ++i)
        if (beams_[i].name == name) return i;
      std::string names;
      for (int i = 0; i < nb; ++i) names += (i ? ", " : "") + beams_[i].name;
      FSI_FAIL("joint between \"" << j.beam_a << "\" and \"" << j.beam_b << "\": unknown beam \""
                                  << name << "\"; the beams are: " << names);
    };
    const int a = find(j.beam_a), b = find(j.beam_b);
    FSI_CHECK(a != b, "joint between \"" << j.beam_a << "\" and \"" << j.beam_b
                                         << "\": a joint needs two different beams");
    double best = std::numeric_limits<double>::infinity();
    int ea = 0, eb = 0;
    for (int x = 0; x < 2; ++x)
      for (int y = 0; y < 2; ++y) {
        const double d = (slot_position(beams_[a], x) - slot_position(beams_[b], y)).norm();
        if (d < best) best = d, ea = x, eb = y;
      }
    const double tol = 1e-6 * std::max(beams_[a].length(), beams_[b].length());
    FSI_CHECK(best <= tol, "joint between \"" << j.beam_a << "\" and \"" << j.beam_b
                                              << "\": the beams' ends do not meet (closest ends are "
                                              << best << " m apart, tolerance " << tol
                                              << " m); move an end or remove the joint");
    if (j.kind == JointKind::Rigid) rigid.unite(2 * a + ea, 2 * b + eb);
    translation.unite(2 * a + ea, 2 * b + eb);
  }

  // Nodes: one per rigid group of beam ends, plus the interior nodes of each beam.
  std::vector<int> group_node(2 * nb, -1);
  std::vector<int> node_translation_key;  // translation group of each node
  auto end_node = [&](int beam, int end) {
    const int slot = 2 * beam + end;
    const int root = rigid.find(slot);
    if (group_node[root] < 0) {
      group_node[root] = mesh_.node_count();
      mesh_.nodes.push_back(slot_position(beams_[beam], end));
      node_translation_key.push_back(translation.find(slot));
    }
    return group_node[root];
  };
  mesh_.beam_nodes.assign(nb, {});
  for (int i = 0; i < nb; ++i) {
    const BeamSpec& b = beams_[i];
    mesh_.beam_names.push_back(b.name);
    auto& bn = mesh_.beam_nodes[i];
    bn.push_back(end_node(i, 0));
    for (int e = 1; e < b.elements; ++e) {
      bn.push_back(mesh_.node_count());
      mesh_.nodes.push_back(b.start + (b.end - b.start) * (static_cast<double>(e) / b.elements));
      node_translation_key.push_back(2 * nb + mesh_.node_count());  // its own group
    }
    bn.push_back(end_node(i, 1));
    for (int e = 0; e < b.elements; ++e) {
      const double L = b.length() / b.elements;
      const Vec2 t = b.tangent();
      elements_.push_back({{bn[e], bn[e + 1]}, i, L, t.x(), t.y()});
      mesh_.elements.push_back({bn[e], bn[e + 1]});
      mesh_.element_beam.push_back(i);
    }
  }

  // Supports.
  const int nn = mesh_.node_count();
  std::map<int, bool> translation_fixed;
  std::vector<bool> rotation_fixed(nn, false);
  for (int i = 0; i < nb; ++i)
    for (int end = 0; end < 2; ++end) {
      const Support s = end == 0 ? beams_[i].support_start : beams_[i].support_end;
      const int node = mesh_.beam_nodes[i][end == 0 ? 0 : beams_[i].elements];
      if (s == Support::Clamped || s == Support::Pinned)
        translation_fixed[node_translation_key[node]] = true;
      if (s == Support::Clamped) rotation_fixed[node] = true;
    }

  // Reduced DOF numbering, node by node (banded).
  dof_map_.assign(3 * nn, -1);
  std::map<int, int> translation_dof;
  dof_count_ = 0;
  for (int n = 0; n < nn; ++n) {
    const int key = node_translation_key[n];
    if (!translation_fixed.count(key)) {
      auto it = translation_dof.find(key);
      if (it == translation_dof.end()) {
        it = translation_dof.emplace(key, dof_count_).first;
        dof_count_ += 2;
      }
      dof_map_[3 * n] = it->second;
      dof_map_[3 * n + 1] = it->second + 1;
    }
    if (!rotation_fixed[n]) dof_map_[3 * n + 2] = dof_count_++;
  }
}

std::array<int, 6> FrameModel::element_dofs(const Element& e) const {
  std::array<int, 6> d{};
  for (int a = 0; a < 2; ++a)
    for (int c = 0; c < 3; ++c) d[3 * a + c] = dof_map_[3 * e.nodes[a] + c];
  return d;
}

void FrameModel::assemble() {
  std::vector<Eigen::Triplet<double>> tk, tm;
  tk.reserve(36 * elements_.size());
  tm.reserve(36 * elements_.size());
  for (const auto& e : elements_) {
    const FrameSection sec = section(e.beam);
    const Mat6 t = rotation(e.c, e.s);
    const Mat6 kg = t.transpose() * local_stiffness(e.length, sec) * t;
    const Mat6 mg = t.transpose() * local_consistent_mass(e.length, sec) * t;
    const auto d = element_dofs(e);
    for (int i = 0; i < 6; ++i) {
      if (d[i] < 0) continue;
      for (int j = 0; j < 6; ++j) {
        if (d[j] < 0) continue;
        tk.emplace_back(d[i], d[j], kg(i, j));
        tm.emplace_back(d[i], d[j], mg(i, j));
      }
    }
  }
  k_.resize(dof_count_, dof_count_);
  m_.resize(dof_count_, dof_count_);
  k_.setFromTriplets(tk.begin(), tk.end());
  m_.setFromTriplets(tm.begin(), tm.end());
}

SparseMatrix FrameModel::rayleigh_damping(double alpha1, double alpha2) const {
  SparseMatrix c = alpha1 * m_ + alpha2 * k_;
  return c;
}

Eigen::VectorXd FrameModel::solve_mass(const Eigen::VectorXd& rhs) const {
  if (dof_count_ == 0) return Eigen::VectorXd::Zero(0);
  Eigen::SimplicialLDLT<SparseMatrix> mass(m_);
  FSI_CHECK(mass.info() == Eigen::Success, "structure: mass matrix factorization failed");
  return mass.solve(rhs);
}

void FrameModel::expand_state(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                              NodalState& state) const {
  state.displacement = expand(u);
  state.velocity = expand(v);
  state.acceleration = expand(a);
}

Eigen::VectorXd FrameModel::expand(const Eigen::VectorXd& reduced) const {
  FSI_CHECK(reduced.size() == dof_count_, "structure: reduced vector has size "
                                              << reduced.size() << ", expected " << dof_count_);
  Eigen::VectorXd out = Eigen::VectorXd::Zero(nodal_size());
  for (int i = 0; i < nodal_size(); ++i)
    if (dof_map_[i] >= 0) out(i) = reduced(dof_map_[i]);
  return out;
}

Eigen::VectorXd FrameModel::reduce_kinematics(const Eigen::VectorXd& nodal) const {
  FSI_CHECK(nodal.size() == nodal_size(), "structure: nodal vector has size "
                                              << nodal.size() << ", expected " << nodal_size()
                                              << " (3 per node)");
  Eigen::VectorXd out = Eigen::VectorXd::Zero(dof_count_);
  std::vector<bool> set(dof_count_, false);
  for (int i = 0; i < nodal_size(); ++i) {
    const int r = dof_map_[i];
    if (r >= 0 && !set[r]) out(r) = nodal(i), set[r] = true;
  }
  return out;
}

Eigen::VectorXd FrameModel::reduce_loads(const Eigen::VectorXd& nodal) const {
  FSI_CHECK(nodal.size() == nodal_size(), "structure: nodal load vector has size "
                                              << nodal.size() << ", expected " << nodal_size()
                                              << " (3 per node)");
  Eigen::VectorXd out = Eigen::VectorXd::Zero(dof_count_);
  for (int i = 0; i < nodal_size(); ++i)
    if (dof_map_[i] >= 0) out(dof_map_[i]) += nodal(i);
  return out;
}

namespace {

/// Consistent nodal loads (global) of a force per length w(xi) [N/m] on the element a -> b,
/// w smooth on [0, split] and on [split, 1]: 5-point Gauss-Legendre on each piece, exact for the
/// product of the cubic shape functions with a load up to degree 6 on each piece.
Vec6 consistent_load_quadrature(const Vec2& a, const Vec2& b,
                                const std::function<Vec2(double)>& w, double split) {
  static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                               0.5384693101056831, 0.9061798459386640};
  static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                               0.4786286704993665, 0.2369268850561891};
  const Vec2 d = b - a;
  const double L = d.norm();
  const Vec2 t = d / L, m(-t.y(), t.x());
  Vec6 local = Vec6::Zero();  // (u_a, v_a, theta_a, u_b, v_b, theta_b)
  for (const auto& [lo, hi] : {std::pair{0.0, split}, std::pair{split, 1.0}}) {
    if (hi <= lo) continue;
    for (int k = 0; k < 5; ++k) {
      const double xi = 0.5 * (lo + hi) + 0.5 * (hi - lo) * gx[k];
      const double wt = 0.5 * (hi - lo) * gw[k] * L;
      const Vec2 f = w(xi);
      const double ft = f.dot(t), fn = f.dot(m);
      local(0) += wt * (1 - xi) * ft;
      local(3) += wt * xi * ft;
      local(1) += wt * (1 - 3 * xi * xi + 2 * xi * xi * xi) * fn;
      local(2) += wt * L * (xi - 2 * xi * xi + xi * xi * xi) * fn;
      local(4) += wt * (3 * xi * xi - 2 * xi * xi * xi) * fn;
      local(5) += wt * L * (-xi * xi + xi * xi * xi) * fn;
    }
  }
  return rotation(t.x(), t.y()).transpose() * local;
}

}  // namespace

Eigen::VectorXd FrameModel::pressure_loads(const std::vector<LoadSpec>& loads, double t) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nodal_size());
  for (const auto& load : loads) {
    const int bi = beam_index(load.beam);
    const BeamSpec& b = beams_[bi];
    const bool uniform = load.distribution == "uniform";
    const bool hydrostatic = load.distribution == "hydrostatic";
    FSI_CHECK(uniform || hydrostatic || load.distribution == "triangular",
              "load on \"" << load.beam << "\": distribution must be \"uniform\", "
                           << "\"triangular\" or \"hydrostatic\", got \"" << load.distribution
                           << "\"");
    FSI_CHECK(load.heavy_end == "start" || load.heavy_end == "end",
              "load on \"" << load.beam << "\": heavy_end must be \"start\" or \"end\", got \""
                           << load.heavy_end << "\"");
    const Vec2 n = b.outward_normal();
    const auto& bn = mesh_.beam_nodes[bi];
    if (hydrostatic) {
      // p(y) = rho |g| max(0, level - y) in the tank frame; the element crossing the level is
      // integrated piecewise so the kink at the free surface is exact.
      const double k = load.density_kg_m3 * load.gravity_m_s2 * b.width_m * load.factor(t);
      for (int e = 0; e < b.elements; ++e) {
        const Vec2 a = mesh_.nodes[bn[e]], c = mesh_.nodes[bn[e + 1]];
        const double ya = a.y(), yc = c.y();
        double split = 0.0;
        if ((ya - load.level_m) * (yc - load.level_m) < 0) split = (load.level_m - ya) / (yc - ya);
        auto w = [&](double xi) {
          const double y = ya + xi * (yc - ya);
          return Vec2(k * std::max(0.0, load.level_m - y) * n);
        };
        const Vec6 fe = consistent_load_quadrature(a, c, w, split);
        f.segment<3>(3 * bn[e]) += fe.head<3>();
        f.segment<3>(3 * bn[e + 1]) += fe.tail<3>();
      }
      continue;
    }
    const double q = load.pressure_pa * b.width_m * load.factor(t);
    auto shape = [&](double s) {
      if (uniform) return 1.0;
      return load.heavy_end == "start" ? 1.0 - s : s;
    };
    for (int e = 0; e < b.elements; ++e) {
      const double s0 = static_cast<double>(e) / b.elements;
      const double s1 = static_cast<double>(e + 1) / b.elements;
      const Vec6 fe = consistent_line_load_global(mesh_.nodes[bn[e]], mesh_.nodes[bn[e + 1]],
                                                  q * shape(s0) * n, q * shape(s1) * n);
      f.segment<3>(3 * bn[e]) += fe.head<3>();
      f.segment<3>(3 * bn[e + 1]) += fe.tail<3>();
    }
  }
  return f;
}

Eigen::VectorXd FrameModel::body_force_loads(const std::function<Vec2(const Vec2&)>& per_mass) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nodal_size());
  for (const auto& e : elements_) {
    const double m = beams_[e.beam].mass_per_length();
    const Vec2 a = mesh_.nodes[e.nodes[0]], c = mesh_.nodes[e.nodes[1]];
    const Vec6 fe = consistent_line_load_global(a, c, m * per_mass(a), m * per_mass(c));
    f.segment<3>(3 * e.nodes[0]) += fe.head<3>();
    f.segment<3>(3 * e.nodes[1]) += fe.tail<3>();
  }
  return f;
}

Eigen::VectorXd FrameModel::self_weight(const Vec2& g) const {
  return body_force_loads([&](const Vec2&) { return g; });
}

Eigen::VectorXd FrameModel::motion_loads(const TankKinematics& motion, double t) const {
  if (!motion.active()) return Eigen::VectorXd::Zero(nodal_size());
  const double w = motion.rate(t), dw = motion.acceleration(t);
  const Vec2 p = motion.pivot();
  return body_force_loads([&](const Vec2& x) {  // w^2 r - dw e_z x r
    const Vec2 r = x - p;
    return Vec2(w * w * r - dw * Vec2(-r.y(), r.x()));
  });
}

Eigen::VectorXd FrameModel::external_loads(const std::vector<LoadSpec>& loads, double t,
                                           const StructureParams& params, const Vec2& g,
                                           const TankKinematics& motion) const {
  Eigen::VectorXd f = pressure_loads(loads, t);
  if (params.gravity) f += self_weight(Eigen::Rotation2Dd(-motion.angle(t)) * g);
  if (params.motion_loads) f += motion_loads(motion, t);
  return f;
}

Vec2 FrameModel::displacement_at(const Eigen::VectorXd& u, int beam, double s) const {
  FSI_CHECK(u.size() == nodal_size(), "structure: nodal displacement has size "
                                          << u.size() << ", expected " << nodal_size());
  const BeamSpec& b = beams_.at(beam);
  s = std::clamp(s, 0.0, 1.0);
  const int n = b.elements;
  const int e = std::min(static_cast<int>(std::floor(s * n)), n - 1);
  const double xi = s * n - e;
  const auto& bn = mesh_.beam_nodes[beam];
  Vec6 dg;
  dg << u.segment<3>(3 * bn[e]), u.segment<3>(3 * bn[e + 1]);
  const Vec2 t = b.tangent();
  const Vec6 dl = rotation(t.x(), t.y()) * dg;
  const double L = b.length() / n;
  const double h1 = 1 - 3 * xi * xi + 2 * xi * xi * xi, h2 = xi - 2 * xi * xi + xi * xi * xi;
  const double h3 = 3 * xi * xi - 2 * xi * xi * xi, h4 = -xi * xi + xi * xi * xi;
  const double ua = (1 - xi) * dl(0) + xi * dl(3);
  const double v = h1 * dl(1) + h2 * L * dl(2) + h3 * dl(4) + h4 * L * dl(5);
  return {t.x() * ua - t.y() * v, t.y() * ua + t.x() * v};
}

}  // namespace fsi::structure
