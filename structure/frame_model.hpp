#pragma once
// The assembled 2D frame model: beams split into equal Euler-Bernoulli frame elements
// (frame_element.hpp), joined at coincident ends by rigid joints (one shared node) or hinges
// (two nodes at one point sharing x and y, each with its own rotation), supported at beam ends
// (clamped: x, y, theta fixed; pinned: x, y fixed; free).
//
// Two numberings:
//  * nodal: 3 values per mesh node (x, y, theta) in node order, the layout of
//    fsi::StructureMesh / fsi::NodalState and of nodal loads (Fx, Fy, Mz);
//  * reduced: the free DOFs only (supports removed, hinge translations merged), on which
//    K, M and C are assembled.
// expand() maps reduced kinematics to nodal (hinge partners get the shared value, supported
// DOFs 0); reduce_loads() is its transpose (loads on hinge partners add, loads on supported DOFs
// go to the reactions and are dropped).

#include "common/case.hpp"
#include "common/structure_interface.hpp"
#include "common/tank_motion.hpp"
#include "structure/frame_element.hpp"

#include <Eigen/Core>
#include <functional>
#include <Eigen/SparseCore>
#include <array>
#include <string>
#include <vector>

namespace fsi::structure {

using SparseMatrix = Eigen::SparseMatrix<double>;

class FrameModel {
public:
  /// Builds nodes, DOF map and K, M. Throws fsi::Error for a beam with elements < 1, a
  /// non-positive length, thickness, width, modulus or density, a joint naming an unknown beam or
  /// the same beam twice, or a joint whose beams have no coincident ends (tolerance
  /// 1e-6 x the longer beam; the message names both beams and the closest end distance).
  FrameModel(std::vector<BeamSpec> beams, std::vector<JointSpec> joints = {});

  const StructureMesh& mesh() const { return mesh_; }
  const std::vector<BeamSpec>& beams() const { return beams_; }
  /// Index of the beam named `name`; throws fsi::Error listing the beams if there is none.
  int beam_index(const std::string& name) const;
  FrameSection section(int beam) const;

  int node_count() const { return mesh_.node_count(); }
  int nodal_size() const { return 3 * node_count(); }  ///< size of nodal vectors
  int dof_count() const { return dof_count_; }         ///< size of reduced vectors
  /// Reduced index of component c (0 = x, 1 = y, 2 = theta) of `node`, or -1 if supported.
  int dof(int node, int c) const { return dof_map_[3 * node + c]; }

  /// Reduced stiffness K [N/m ...] and consistent mass M [kg ...] (per beam width as given).
  const SparseMatrix& stiffness() const { return k_; }
  const SparseMatrix& mass() const { return m_; }
  /// Rayleigh damping C = alpha1 M + alpha2 K (alpha1 [1/s], alpha2 [s]).
  SparseMatrix rayleigh_damping(double alpha1, double alpha2) const;
  /// Accelerations M^-1 rhs on the reduced DOFs (the consistent initial acceleration of a
  /// solver: rhs = f - C v - internal force). Throws fsi::Error if M does not factorize.
  Eigen::VectorXd solve_mass(const Eigen::VectorXd& rhs) const;
  /// Reduced displacement, velocity and acceleration expanded into nodal `state`.
  void expand_state(const Eigen::VectorXd& u, const Eigen::VectorXd& v, const Eigen::VectorXd& a,
                    NodalState& state) const;

  /// Reduced -> nodal kinematics (size nodal_size()).
  Eigen::VectorXd expand(const Eigen::VectorXd& reduced) const;
  /// Nodal kinematics -> reduced (each reduced DOF takes the value of its first nodal DOF).
  Eigen::VectorXd reduce_kinematics(const Eigen::VectorXd& nodal) const;
  /// Nodal loads -> reduced loads (transpose of expand(): hinge partners add up).
  Eigen::VectorXd reduce_loads(const Eigen::VectorXd& nodal) const;

  /// Nodal consistent loads [N, N, N m] at time t [s] of the prescribed pressures: line load
  /// q = p * width * factor(t) [N/m] along the beam's outward_normal(), uniform or triangular
  /// (peak at heavy_end, 0 at the other end). Throws fsi::Error for an unknown beam,
  /// distribution or heavy_end.
  Eigen::VectorXd pressure_loads(const std::vector<LoadSpec>& loads, double t_s) const;
  /// Nodal consistent self-weight loads of rho A g [N/m] for gravity g [m/s^2] (tank frame).
  Eigen::VectorXd self_weight(const Vec2& gravity_m_s2) const;
  /// Nodal consistent loads of the tank frame's inertial body force at time t on the beams at
  /// their rest positions: rho A (theta'^2 r - theta'' e_z x r) [N/m], r = x - pivot, the
  /// centrifugal and Euler forces of the roll (a point fixed in the tank accelerates by
  /// theta'' e_z x r - theta'^2 r). The Coriolis force of the beams' own motion, -2 theta' e_z x
  /// u', and the change of r with the displacement are left out (small-displacement loads; both
  /// vanish with the beams' motion relative to the tank). Zero without motion.
  Eigen::VectorXd motion_loads(const TankKinematics& motion, double t_s) const;
  /// pressure_loads(loads, t), plus self_weight if params.gravity, of gravity turned into the
  /// tank frame at t (R(-theta(t)) g: it stays vertical while the tank rolls), plus
  /// motion_loads(motion, t) if params.motion_loads.
  Eigen::VectorXd external_loads(const std::vector<LoadSpec>& loads, double t_s,
                                 const StructureParams& params, const Vec2& gravity_m_s2,
                                 const TankKinematics& motion = TankKinematics()) const;

  /// Displacement [m] (global x, y) of the point at arc-length fraction s in [0, 1] of `beam`,
  /// interpolated inside its element with the element shape functions (linear axially,
  /// Hermite cubic transversely). `nodal_u` has size nodal_size().
  Vec2 displacement_at(const Eigen::VectorXd& nodal_u, int beam, double s) const;

  /// A frame element: its two nodes, its beam, its reference length [m] and axis direction
  /// (c, s) = (cos, sin), node 1 -> node 2.
  struct Element {
    std::array<int, 2> nodes;
    int beam;
    double length, c, s;
  };
  const std::vector<Element>& elements() const { return elements_; }
  /// Reduced index of each of the element's 6 global DOFs (x, y, theta at node 1, then node 2),
  /// -1 where supported.
  std::array<int, 6> element_dofs(const Element& e) const;

private:
  /// Nodal consistent loads of the body force rho A b(x) [N/m], b a field per unit mass [m/s^2]
  /// that is linear along each element (its end values give the exact consistent loads).
  Eigen::VectorXd body_force_loads(const std::function<Vec2(const Vec2&)>& per_mass) const;

  void build_nodes(const std::vector<JointSpec>& joints);
  void assemble();

  std::vector<BeamSpec> beams_;
  StructureMesh mesh_;
  std::vector<Element> elements_;
  std::vector<int> dof_map_;   // 3 * node + c -> reduced index or -1
  int dof_count_ = 0;
  SparseMatrix k_, m_;
};

}  // namespace fsi::structure
