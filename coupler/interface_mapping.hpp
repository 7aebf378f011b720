#pragma once
// Particle-group mapping between the fluid's structural particles and the beam elements
// (Hwang et al. 2016, "Numerical simulations of sloshing flows with elastic baffles by using a
// particle-based fluid-structure interaction analysis method", Ocean Eng. 118; the reference
// paper's Figs. 2-3). It lives in the coupler, as preCICE keeps mapping in its coupling layer:
// the fluid knows only its particles, the structure only its nodes and elements.
//
// Groups: every structural particle (wall and dummy layers) belongs to the beam element whose
// section it lies in (nearest element, perpendicular distance <= the fluid's announced depth
// + l0/2). All particles of one element form a group.
//
// Force: each wetted particle carries F_i = p_i L_i W n_i (window-mean pressure, the wall length
// it represents, the beam width W, its outward normal). The forces of a group are applied to
// its element's nodes as a consistent load: each F_i is projected with the element's shape
// functions at the particle's position along it (linear axially, Hermite cubic transversely),
// giving nodal forces and moments whose resultant equals sum F_i exactly.
//
// Deformation: a group moves as one rigid body with its section: the mean of its two nodes'
// translation, velocity and acceleration, rotated about the section centre by the mean nodal
// rotation (angular velocity, angular acceleration):
//   d_p = u_c + (R(theta_c) - I) r0,  v_p = v_c + w x r,  a_p = a_c + alpha x r - w^2 r,
// r = R(theta_c) r0, r0 the particle's reference offset from the section centre.
// Everything is in the tank frame; the fluid composes it with the tank's roll.

#include "common/case.hpp"
#include "common/protocol.hpp"

#include <Eigen/Core>
#include <vector>

namespace fsi::coupling {

class InterfaceMapping {
public:
  /// Builds the groups. Throws fsi::Error when the two sides do not describe the same walls:
  /// a particle on no beam (names the particle, its position, the nearest beam and distance)
  /// or a beam without wetted particles (names the beam).
  InterfaceMapping(const protocol::FluidHello& fluid, const protocol::StructureHello& structure);

  std::size_t particle_count() const { return element_.size(); }
  std::size_t node_count() const { return nodes_.size(); }
  /// Element (group) of each particle.
  const std::vector<int>& particle_element() const { return element_; }
  /// The root-mean-square distance of the particles from their section centres [m]: how far a
  /// section rotation of 1 rad moves the fluid's wall, the length that puts rotations on the
  /// scale of displacements (coupler/acceleration.hpp).
  double rotation_lever() const;

  /// Nodal loads (Fx, Fy, Mz per node) [N, N, N m] from per-particle pressures [Pa]. With the
  /// nodal displacements `u` (3 per node; coupling.loads = "follower") every group's loads are
  /// turned by its section's rotation theta_c, as a pressure on the swung wall acts; without,
  /// along the undeformed normals (linear theory).
  Eigen::VectorXd nodal_loads(const std::vector<double>& pressure, const std::vector<double>* u = nullptr) const;
  /// Net force sum_i p_i L_i W n_i [N] of the same pressures, as the fluid side sees it (n_i
  /// turned by theta_c with `u`).
  Vec2 fluid_force(const std::vector<double>& pressure, const std::vector<double>* u = nullptr) const;

  /// Particle displacement, velocity, acceleration (2 per particle) from nodal ones (3 per
  /// node: x, y, rotation and their rates).
  void particle_kinematics(const std::vector<double>& u, const std::vector<double>& v,
                           const std::vector<double>& a, std::vector<double>& d_out,
                           std::vector<double>& v_out, std::vector<double>& a_out) const;

private:
  /// The rotation R(theta_c) of element e's section (identity without u).
  Eigen::Matrix2d section_rotation(int e, const std::vector<double>* u) const;
  struct Element {
    int a, b, beam;
    Vec2 centre, tangent, normal;  // normal = tangent rotated +90 deg
    double length;
  };
  std::vector<Vec2> nodes_;
  std::vector<Element> elements_;
  std::vector<double> beam_width_;
  std::vector<int> element_;        // per particle
  std::vector<double> xi_;          // per particle: position along its element in [0, 1]
  std::vector<Vec2> offset_;        // per particle: reference offset from the section centre
  std::vector<Vec2> force_dir_;     // per particle: L_i W n_i [m^2]
};

}  // namespace fsi::coupling
