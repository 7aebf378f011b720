// Cell-linked list against brute force, and order independence of the thread count.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>

#include "fluid/neighbor_search.hpp"

using fsi::fluid::NeighborList;
using Vec2 = Eigen::Vector2d;

TEST(NeighborSearch, MatchesBruteForce) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-0.3, 0.5);
  std::vector<Vec2> x(1500);
  for (auto& p : x) p = Vec2(U(rng), 0.5 * U(rng));
  std::vector<std::uint8_t> wants(x.size(), 1);
  for (std::size_t i = 0; i < x.size(); i += 7) wants[i] = 0;
  const double r = 0.037;
  NeighborList nl;
  nl.build(x, wants, r);
  for (int i = 0; i < static_cast<int>(x.size()); ++i) {
    std::vector<int> got(nl.count(i)), ref;
    for (int k = nl.begin(i); k < nl.end(i); ++k) got[k - nl.begin(i)] = nl.at(k);
    if (wants[i])
      for (int j = 0; j < static_cast<int>(x.size()); ++j)
        if (j != i && (x[j] - x[i]).norm() < r) ref.push_back(j);
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, ref) << "particle " << i;
  }
}

TEST(NeighborSearch, SameListsForAnyThreadCount) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Vec2> x(3000);
  for (auto& p : x) p = Vec2(U(rng), U(rng));
  std::vector<std::uint8_t> wants(x.size(), 1);
  const int saved = omp_get_max_threads();
  NeighborList a, b;
  omp_set_num_threads(1);
  a.build(x, wants, 0.05);
  omp_set_num_threads(std::max(2, saved));
  b.build(x, wants, 0.05);
  omp_set_num_threads(saved);
  ASSERT_EQ(a.total(), b.total());
  for (int i = 0; i < static_cast<int>(x.size()); ++i) {
    ASSERT_EQ(a.begin(i), b.begin(i));
    for (int k = a.begin(i); k < a.end(i); ++k) ASSERT_EQ(a.at(k), b.at(k));
  }
}
