#pragma once
// The opaque saved state of the frame solvers (StructureSolver::save_state): a tag naming the
// solver, the vector length n, then the solver's vectors one after the other. Restoring checks
// the tag and sizes, so that a state saved by another solver or model is refused with its name.

#include "common/error.hpp"

#include <Eigen/Core>
#include <initializer_list>
#include <string>
#include <vector>

namespace fsi::structure {

inline std::vector<double> pack_state(double tag, int n, std::initializer_list<const Eigen::VectorXd*> parts) {
  std::vector<double> s;
  s.reserve(2 + parts.size() * static_cast<std::size_t>(n));
  s.push_back(tag);
  s.push_back(n);
  for (const Eigen::VectorXd* x : parts) s.insert(s.end(), x->data(), x->data() + n);
  return s;
}

/// Fills `parts` (each of length n) from `s`; throws fsi::Error naming `solver` if `s` was not
/// saved by a solver with this tag and size.
inline void unpack_state(const std::vector<double>& s, double tag, int n, std::initializer_list<Eigen::VectorXd*> parts,
                         const std::string& solver) {
  const std::size_t expected = 2 + parts.size() * static_cast<std::size_t>(n);
  FSI_CHECK(s.size() == expected && s[0] == tag && s[1] == n,
            "structure: saved state does not belong to this " << solver << " model (size " << s.size()
                                                              << ", expected " << expected << ")");
  const double* p = s.data() + 2;
  for (Eigen::VectorXd* x : parts) {
    *x = Eigen::Map<const Eigen::VectorXd>(p, n);
    p += n;
  }
}

}  // namespace fsi::structure
