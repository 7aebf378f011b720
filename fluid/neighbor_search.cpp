#include "fluid/neighbor_search.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace fsi::fluid {

void NeighborList::build(const std::vector<Eigen::Vector2d>& x, const std::vector<std::uint8_t>& wants_list,
                         double radius_m) {
  FSI_CHECK(radius_m > 0.0, "neighbour search radius must be > 0");
  radius_ = radius_m;
  const int n = static_cast<int>(x.size());
  offsets_.assign(static_cast<std::size_t>(n) + 1, 0);
  indices_.clear();
  if (n == 0) return;

  Eigen::Vector2d lo = x[0], hi = x[0];
  for (const auto& p : x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double h = radius_m;
  const long nx = static_cast<long>((hi.x() - lo.x()) / h) + 1;
  const long ny = static_cast<long>((hi.y() - lo.y()) / h) + 1;
  FSI_CHECK(nx * ny < 200'000'000L, "neighbour search grid too large (" << nx << " x " << ny
                                                                        << " cells): particles far apart");
  const auto cell_xy = [&](const Eigen::Vector2d& p, long& cx, long& cy) {
    cx = std::min(nx - 1, static_cast<long>((p.x() - lo.x()) / h));
    cy = std::min(ny - 1, static_cast<long>((p.y() - lo.y()) / h));
  };

  // Stable counting sort of particles by cell.
  cell_start_.assign(static_cast<std::size_t>(nx * ny) + 1, 0);
  cell_of_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    long cx, cy;
    cell_xy(x[static_cast<std::size_t>(i)], cx, cy);
    const int c = static_cast<int>(cy * nx + cx);
    cell_of_[static_cast<std::size_t>(i)] = c;
    ++cell_start_[static_cast<std::size_t>(c) + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  sorted_.resize(static_cast<std::size_t>(n));
  {
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (int i = 0; i < n; ++i) sorted_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[i])]++)] = i;
  }

  // Per-thread contiguous chunks (static schedule) -> concatenated in thread order.
  const double r2max = h * h;
  const int nt = omp_get_max_threads();
  thread_buf_.resize(static_cast<std::size_t>(nt));
  thread_cnt_.resize(static_cast<std::size_t>(nt));
  std::vector<int> chunk_begin(static_cast<std::size_t>(nt) + 1, 0);
  for (int t = 0; t <= nt; ++t) chunk_begin[static_cast<std::size_t>(t)] = static_cast<int>((long)n * t / nt);

#pragma omp parallel num_threads(nt)
  {
    const int t = omp_get_thread_num();
    auto& buf = thread_buf_[static_cast<std::size_t>(t)];
    auto& cnt = thread_cnt_[static_cast<std::size_t>(t)];
    buf.clear();
    cnt.clear();
    for (int i = chunk_begin[static_cast<std::size_t>(t)]; i < chunk_begin[static_cast<std::size_t>(t) + 1]; ++i) {
      const std::size_t before = buf.size();
      if (wants_list[static_cast<std::size_t>(i)]) {
        const Eigen::Vector2d xi = x[static_cast<std::size_t>(i)];
        long cx, cy;
        cell_xy(xi, cx, cy);
        for (long yy = std::max(0L, cy - 1); yy <= std::min(ny - 1, cy + 1); ++yy)
          for (long xx = std::max(0L, cx - 1); xx <= std::min(nx - 1, cx + 1); ++xx) {
            const std::size_t c = static_cast<std::size_t>(yy * nx + xx);
            for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
              const int j = sorted_[static_cast<std::size_t>(k)];
              if (j == i) continue;
              if ((x[static_cast<std::size_t>(j)] - xi).squaredNorm() < r2max) buf.push_back(j);
            }
          }
      }
      cnt.push_back(static_cast<int>(buf.size() - before));
    }
  }
  std::size_t total = 0;
  for (int t = 0; t < nt; ++t) total += thread_buf_[static_cast<std::size_t>(t)].size();
  indices_.resize(total);
  std::size_t pos = 0;
  int i = 0;
  for (int t = 0; t < nt; ++t) {
    const auto& buf = thread_buf_[static_cast<std::size_t>(t)];
    std::copy(buf.begin(), buf.end(), indices_.begin() + static_cast<long>(pos));
    for (int c : thread_cnt_[static_cast<std::size_t>(t)]) {
      offsets_[static_cast<std::size_t>(i) + 1] = offsets_[static_cast<std::size_t>(i)] + c;
      ++i;
    }
    pos += buf.size();
  }
}

}  // namespace fsi::fluid
