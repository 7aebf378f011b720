#pragma once
// The interface every structural solver implements, and that the coupler drives.
// A solver announces its mesh once; per window it receives nodal loads, advances by dt_s and
// returns nodal displacement, velocity and acceleration. State can be saved and restored
// (implicit coupling iterations, checkpoints).
//
// Layout: 3 values per node, in node order: (x, y, rotation) for kinematics [m, m, rad] and
// their rates; (Fx, Fy, Mz) for loads [N, N, N m] (per the beam width). Coordinates are the tank
// (body) frame. Nodes joined by a hinge are distinct nodes at the same position that share
// translations; a rigid joint shares a single node.

#include "common/window_load.hpp"

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace fsi {

struct StructureMesh {
  std::vector<Eigen::Vector2d> nodes;          ///< reference positions [m]
  std::vector<std::array<int, 2>> elements;    ///< node indices of each 2-node frame element
  std::vector<int> element_beam;               ///< beam index of each element
  std::vector<std::string> beam_names;         ///< beam index -> name
  std::vector<std::vector<int>> beam_nodes;    ///< beam index -> its nodes, start to end
  int dofs_per_node() const { return 3; }
  int node_count() const { return static_cast<int>(nodes.size()); }
};

/// Nodal kinematics, each of size 3 * node_count().
struct NodalState {
  Eigen::VectorXd displacement;
  Eigen::VectorXd velocity;
  Eigen::VectorXd acceleration;
};

class StructureSolver {
public:
  virtual ~StructureSolver() = default;
  /// Registry name, e.g. "beam-fem".
  virtual std::string name() const = 0;
  virtual const StructureMesh& mesh() const = 0;
  /// Sets the nodal loads (size 3 * nodes) of the next advance(): the window-mean loads of the
  /// reference paper's Eq. (1), held over the step as window_load() says.
  virtual void set_loads(const Eigen::VectorXd& nodal_loads) = 0;
  /// How set_loads()'s load acts over the next advance() (WindowLoad).
  virtual WindowLoad window_load() const = 0;
  /// Advances the state by dt_s [s].
  virtual void advance(double dt_s) = 0;
  virtual const NodalState& state() const = 0;
  /// Opaque state vector (kinematics, loads, any internal history) for save/restore.
  virtual std::vector<double> save_state() const = 0;
  virtual void restore_state(const std::vector<double>& saved) = 0;
  /// Total mechanical energy (kinetic + strain) [J], for energy checks.
  virtual double energy() const = 0;
};

}  // namespace fsi
