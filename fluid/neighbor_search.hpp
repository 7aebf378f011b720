#pragma once
// Cell-linked-list neighbour search, rebuilt every step.
//
// Cells of size `radius`; particles are bucketed by a stable counting sort, so each particle's
// list is ordered by (cell in fixed 3x3 order, particle index): the same positions give the
// same lists, and so the same floating-point sums, for any thread count.
// The lists are stored in CSR form (offsets/indices) and contain every j != i with
// |x_j - x_i| < radius. Only particles with `wants_list[i] != 0` get a list (dummy particles
// need none); all particles are candidates.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace fsi::fluid {

class NeighborList {
public:
  /// Builds the lists. radius_m > 0; positions must be finite (the solver's guard runs first).
  void build(const std::vector<Eigen::Vector2d>& x, const std::vector<std::uint8_t>& wants_list,
             double radius_m);

  double radius() const { return radius_; }
  int begin(int i) const { return offsets_[static_cast<std::size_t>(i)]; }
  int end(int i) const { return offsets_[static_cast<std::size_t>(i) + 1]; }
  int at(int k) const { return indices_[static_cast<std::size_t>(k)]; }
  int count(int i) const { return end(i) - begin(i); }
  std::size_t total() const { return indices_.size(); }
  std::size_t memory_bytes() const {
    return (offsets_.capacity() + indices_.capacity() + cell_start_.capacity() + sorted_.capacity()) *
           sizeof(int);
  }

private:
  double radius_ = 0.0;
  std::vector<int> offsets_, indices_;
  std::vector<int> cell_start_, sorted_, cell_of_;
  std::vector<std::vector<int>> thread_buf_;
  std::vector<std::vector<int>> thread_cnt_;
};

}  // namespace fsi::fluid
