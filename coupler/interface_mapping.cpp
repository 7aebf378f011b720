#include "coupler/interface_mapping.hpp"

#include "common/error.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace fsi::coupling {

namespace {
Vec2 cross_z(double w, const Vec2& r) { return {-w * r.y(), w * r.x()}; }
}  // namespace

InterfaceMapping::InterfaceMapping(const protocol::FluidHello& fluid,
                                   const protocol::StructureHello& s) {
  const std::size_t nn = s.node_count();
  for (std::size_t i = 0; i < nn; ++i) nodes_.emplace_back(s.nodes[2 * i], s.nodes[2 * i + 1]);
  beam_width_ = s.beam_widths;
  for (std::size_t e = 0; e < s.elements.size() / 2; ++e) {
    Element el;
    el.a = s.elements[2 * e];
    el.b = s.elements[2 * e + 1];
    el.beam = s.element_beam[e];
    const Vec2 d = nodes_[el.b] - nodes_[el.a];
    el.length = d.norm();
    FSI_CHECK(el.length > 0, "StructureHello: element " << e << " has zero length");
    el.tangent = d / el.length;
    el.normal = Vec2(-el.tangent.y(), el.tangent.x());
    el.centre = 0.5 * (nodes_[el.a] + nodes_[el.b]);
    elements_.push_back(el);
  }
  // A boundary particle lies up to depth + l0/2 off its wall line; in the corner block where two
  // walls meet it also lies up to as far beyond the beam's end, along the beam.
  const double tol = fluid.depth_m + 0.5 * fluid.l0_m + 1e-9;
  const std::size_t np = fluid.count();
  std::vector<int> wetted_per_beam(s.beam_names.size(), 0);
  for (std::size_t p = 0; p < np; ++p) {
    const Vec2 x(fluid.positions[2 * p], fluid.positions[2 * p + 1]);
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity(), best_xi = 0.0;
    for (std::size_t e = 0; e < elements_.size(); ++e) {
      const Element& el = elements_[e];
      const double xi = std::clamp((x - nodes_[el.a]).dot(el.tangent) / el.length, 0.0, 1.0);
      const double d = (x - (nodes_[el.a] + xi * el.length * el.tangent)).norm();
      if (d < best_d - 1e-12) best = static_cast<int>(e), best_d = d, best_xi = xi;
    }
    double off = best_d, beyond = 0.0;  // off the wall line, and beyond the beam's end along it
    if (best >= 0) {
      const Element& el = elements_[best];
      const Vec2 r = x - (nodes_[el.a] + best_xi * el.length * el.tangent);
      off = std::abs(r.dot(el.normal));
      beyond = std::abs(r.dot(el.tangent));
    }
    FSI_CHECK(best >= 0 && off <= tol && beyond <= tol,
              "interface mismatch: fluid structural particle " << p << " at (" << x.x() << ", "
                  << x.y() << ") m lies " << best_d << " m from the nearest beam"
                  << (best >= 0 ? " \"" + s.beam_names[elements_[best].beam] + "\"" : "") << " ("
                  << off << " m off its line, " << beyond << " m beyond its end), more than the tolerance "
                  << tol << " m; fluid and structure do not describe the same elastic walls");
    element_.push_back(best);
    xi_.push_back(best_xi);
    offset_.push_back(x - elements_[best].centre);
    const Vec2 n(fluid.normals[2 * p], fluid.normals[2 * p + 1]);
    const double w = beam_width_[elements_[best].beam];
    force_dir_.push_back(fluid.lengths[p] * w * n);
    if (fluid.lengths[p] > 0) ++wetted_per_beam[elements_[best].beam];
  }
  for (std::size_t b = 0; b < wetted_per_beam.size(); ++b)
    FSI_CHECK(wetted_per_beam[b] > 0, "interface mismatch: elastic beam \""
                                          << s.beam_names[b]
                                          << "\" is wetted by no fluid structural particle; "
                                             "fluid and structure do not describe the same "
                                             "elastic walls");
}

Eigen::Matrix2d InterfaceMapping::section_rotation(int e, const std::vector<double>* u) const {
  if (!u) return Eigen::Matrix2d::Identity();
  const Element& el = elements_[e];
  return Eigen::Rotation2Dd(0.5 * ((*u)[3 * el.a + 2] + (*u)[3 * el.b + 2])).toRotationMatrix();
}

Eigen::VectorXd InterfaceMapping::nodal_loads(const std::vector<double>& pressure, const std::vector<double>* u) const {
  FSI_CHECK(pressure.size() == element_.size(), "internal: pressure count mismatch");
  FSI_CHECK(!u || u->size() == 3 * nodes_.size(), "internal: nodal displacement size mismatch");
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(nodes_.size()));
  for (std::size_t p = 0; p < element_.size(); ++p) {
    const Vec2 F = pressure[p] * force_dir_[p];
    if (F.x() == 0.0 && F.y() == 0.0) continue;
    const Element& el = elements_[element_[p]];
    const double xi = xi_[p], L = el.length;
    const double ft = F.dot(el.tangent), fn = F.dot(el.normal);
    // Shape functions: linear axial, Hermite cubic transverse (v along el.normal, theta = dv/ds).
    const double n1 = 1 - 3 * xi * xi + 2 * xi * xi * xi, n3 = 3 * xi * xi - 2 * xi * xi * xi;
    const double n2 = L * (xi - 2 * xi * xi + xi * xi * xi), n4 = L * (-xi * xi + xi * xi * xi);
    // follower: the section's axes turned with it; the components along them are unchanged
    const Eigen::Matrix2d R = section_rotation(element_[p], u);
    const Vec2 fa = R * ((1 - xi) * ft * el.tangent + n1 * fn * el.normal);
    const Vec2 fb = R * (xi * ft * el.tangent + n3 * fn * el.normal);
    f[3 * el.a] += fa.x();
    f[3 * el.a + 1] += fa.y();
    f[3 * el.a + 2] += n2 * fn;
    f[3 * el.b] += fb.x();
    f[3 * el.b + 1] += fb.y();
    f[3 * el.b + 2] += n4 * fn;
  }
  return f;
}

Vec2 InterfaceMapping::fluid_force(const std::vector<double>& pressure, const std::vector<double>* u) const {
  Vec2 F = Vec2::Zero();
  for (std::size_t p = 0; p < element_.size(); ++p)
    F += section_rotation(element_[p], u) * (pressure[p] * force_dir_[p]);
  return F;
}

void InterfaceMapping::particle_kinematics(const std::vector<double>& u,
                                           const std::vector<double>& v,
                                           const std::vector<double>& a,
                                           std::vector<double>& d_out, std::vector<double>& v_out,
                                           std::vector<double>& a_out) const {
  const std::size_t np = element_.size();
  d_out.assign(2 * np, 0.0);
  v_out.assign(2 * np, 0.0);
  a_out.assign(2 * np, 0.0);
  auto mean = [](const std::vector<double>& q, int i, int j, int c) {
    return 0.5 * (q[3 * i + c] + q[3 * j + c]);
  };
  for (std::size_t p = 0; p < np; ++p) {
    const Element& el = elements_[element_[p]];
    const Vec2 uc(mean(u, el.a, el.b, 0), mean(u, el.a, el.b, 1));
    const Vec2 vc(mean(v, el.a, el.b, 0), mean(v, el.a, el.b, 1));
    const Vec2 ac(mean(a, el.a, el.b, 0), mean(a, el.a, el.b, 1));
    const double th = mean(u, el.a, el.b, 2), w = mean(v, el.a, el.b, 2),
                 al = mean(a, el.a, el.b, 2);
    const Vec2& r0 = offset_[p];
    const double c = std::cos(th), s = std::sin(th);
    const Vec2 r(c * r0.x() - s * r0.y(), s * r0.x() + c * r0.y());
    const Vec2 d = uc + r - r0;
    const Vec2 vel = vc + cross_z(w, r);
    const Vec2 acc = ac + cross_z(al, r) - w * w * r;
    d_out[2 * p] = d.x();
    d_out[2 * p + 1] = d.y();
    v_out[2 * p] = vel.x();
    v_out[2 * p + 1] = vel.y();
    a_out[2 * p] = acc.x();
    a_out[2 * p + 1] = acc.y();
  }
}

double InterfaceMapping::rotation_lever() const {
  double s = 0.0;
  for (const Vec2& r0 : offset_) s += r0.squaredNorm();
  return offset_.empty() ? 0.0 : std::sqrt(s / static_cast<double>(offset_.size()));
}

}  // namespace fsi::coupling
