// The implicit scheme's fixed-point accelerations (coupler/acceleration.hpp) on linear maps whose
// answers are known: x -> H(x) = A x + b with fixed point x* = (I - A)^-1 b.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "coupler/acceleration.hpp"

namespace {

using fsi::coupling::AitkenRelaxation;
using fsi::coupling::FixedPointAcceleration;
using fsi::coupling::IqnIls;

/// A = Q diag(lambda) Q^T with a fixed orthogonal Q: eigenvalues beyond the unit circle make
/// the plain iteration x -> H(x) diverge (as added mass does in the weak scheme).
struct LinearMap {
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  explicit LinearMap(const std::vector<double>& lambda) {
    const auto n = static_cast<Eigen::Index>(lambda.size());
    Eigen::MatrixXd M(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) M(i, j) = std::sin(1.0 + 3.0 * double(i) + 7.0 * double(j * j));
    const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(M).householderQ();
    A = Q * Eigen::VectorXd::Map(lambda.data(), n).asDiagonal() * Q.transpose();
    b = Eigen::VectorXd::LinSpaced(n, 1.0, 2.0);
  }
  std::vector<double> operator()(const std::vector<double>& x) const {
    const Eigen::VectorXd h = A * Eigen::VectorXd::Map(x.data(), static_cast<Eigen::Index>(x.size())) + b;
    return {h.data(), h.data() + h.size()};
  }
  Eigen::VectorXd fixed_point() const {
    return (Eigen::MatrixXd::Identity(A.rows(), A.cols()) - A).partialPivLu().solve(b);
  }
};

/// Iterations until |H(x) - x| / |H(x)| <= tol (the coupler's test), at most `cap`.
template <class Map>
int iterate(FixedPointAcceleration& acc, const Map& H, std::vector<double>& x, double tol, int cap) {
  acc.start_window();
  for (int it = 1; it <= cap; ++it) {
    const auto h = H(x);
    double rr = 0.0, hh = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      rr += (h[i] - x[i]) * (h[i] - x[i]);
      hh += h[i] * h[i];
    }
    if (std::sqrt(rr / hh) <= tol) return it;
    acc.next(x, h);
  }
  return cap + 1;
}

const std::vector<double> kLambda{-1.5, -0.9, 0.3, 0.7, 1.3, -2.0};  // |lambda| > 1: plain diverges

TEST(IqnIls, SolvesALinearMapInAtMostNPlusTwoEvaluations) {
  // With n = 6 unknowns the least-squares model is exact after n secant pairs (IQN-ILS is then
  // GMRES on (I - A) x = b: Haelterman et al. 2009), so the (n + 2)-th evaluation meets 1e-10.
  const LinearMap H(kLambda);
  IqnIls acc(0.5, 0);
  std::vector<double> x(kLambda.size(), 0.0);
  const int it = iterate(acc, H, x, 1e-10, 50);
  std::cout << "[ measured ] IQN-ILS, 6 unknowns: converged at evaluation " << it << "\n";
  EXPECT_LE(it, static_cast<int>(kLambda.size()) + 2);
  EXPECT_LT((Eigen::VectorXd::Map(x.data(), 6) - H.fixed_point()).norm(), 1e-8);
}

TEST(IqnIls, ReusedWindowsStartTheNextWindowConverged) {
  // Two windows of the same map: with the first window's columns kept (reused_windows = 1) the
  // second converges at its second evaluation; starting the model empty it takes as long again.
  const LinearMap H(kLambda);
  IqnIls reuse(0.5, 1), fresh(0.5, 0);
  std::vector<double> x(6, 0.0), y(6, 0.0);
  iterate(reuse, H, x, 1e-10, 50);
  iterate(fresh, H, y, 1e-10, 50);
  std::vector<double> x2(6, 0.3), y2(6, 0.3);  // a new predictor
  const int with = iterate(reuse, H, x2, 1e-10, 50);
  const int without = iterate(fresh, H, y2, 1e-10, 50);
  std::cout << "[ measured ] second window: " << with << " evaluations with reuse, " << without << " without\n";
  EXPECT_LE(with, 2);
  EXPECT_GE(without, 5);
  EXPECT_EQ(reuse.columns(), 6);  // the QR filter keeps no more independent columns than unknowns
}

TEST(IqnIls, ANoProgressMapGivesFiniteIterates) {
  // H(x) = x + 1: the residual never changes, every difference column is zero and is dropped;
  // the update falls back to relaxation instead of dividing by zero.
  IqnIls acc(0.5, 0);
  acc.start_window();
  std::vector<double> x(3, 0.0);
  for (int it = 0; it < 5; ++it) {
    std::vector<double> h(x);
    for (double& v : h) v += 1.0;
    acc.next(x, h);
  }
  for (double v : x) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(x[0], 2.5, 1e-12);  // five relaxations of 0.5
}

TEST(Aitken, IsTheSecantMethodOnAScalarMap) {
  // H(x) = -3 x + 4 (x* = 1; plain iteration diverges): after one relaxation Aitken's factor is
  // the exact secant step, so the third evaluation is converged.
  const LinearMap H({-3.0});
  AitkenRelaxation acc(0.5);
  std::vector<double> x{0.0};
  Eigen::VectorXd xs = H.fixed_point();
  const int it = iterate(acc, H, x, 1e-12, 50);
  EXPECT_LE(it, 3);
  EXPECT_NEAR(x[0], xs[0], 1e-12);
}

// The implicit scheme's map where the fluid's pressure is clamped at zero: a structure answer
// u = c p to a pressure p = max(0, P0 - s x) that falls as the wall moves away, x* = c P0 / (1 + c s).
// With H(x) = max(0, 1 - 10 x) (x* = 1/11) from x = 0.05 the second and third iterates are in
// tension (H = 0 for both); the plain secant then takes omega = 1 to x = H = 0, the unloaded
// answer, and cycles back there (12 evaluations, x = 0 twice, worked by hand and in Python);
// keeping omega on the flat part converges in 7.
TEST(Aitken, KeepsItsFactorWhereTheClampedMapIsFlat) {
  const auto H = [](const std::vector<double>& x) { return std::vector<double>{std::max(0.0, 1.0 - 10.0 * x[0])}; };
  AitkenRelaxation acc(0.5);
  std::vector<double> x{0.05};
  std::vector<double> seen;
  const auto recording = [&](const std::vector<double>& y) {
    seen.push_back(y[0]);
    return H(y);
  };
  const int it = iterate(acc, recording, x, 1e-10, 50);
  EXPECT_LE(it, 7);
  EXPECT_NEAR(x[0], 1.0 / 11.0, 1e-10);
  for (std::size_t i = 0; i < seen.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(seen[i], seen[j]) << "iterates " << j + 1 << " and " << i + 1 << " repeat";
}

// A window whose every pass so far got the same answer (the fluid put the whole interface in
// tension: no load at all) tries that answer itself once: if the unloaded beams are in tension
// too, it is the fixed point. Measured in the paper's tank at l0 = 0.004 m: windows 1-4 after
// the impulsive start took 13-14 passes halving towards it at the first factor 0.5, 3 with
// this (docs/stability.md, "The window load"). On a constant map: 3 evaluations, 35 without.
TEST(Aitken, TriesTheAnswerItselfWhereTheMapIsFlatFromTheStart) {
  const auto C = [](const std::vector<double>&) { return std::vector<double>{0.3, -0.2}; };
  AitkenRelaxation acc(0.5);
  std::vector<double> x{0.7, 0.1};
  EXPECT_EQ(iterate(acc, C, x, 1e-10, 50), 3);
  EXPECT_EQ(x, (std::vector<double>{0.3, -0.2}));
}

TEST(Acceleration, UnknownNameIsRefusedWithTheChoices) {
  try {
    fsi::coupling::make_acceleration("anderson", 0.5, 0);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("aitken, iqn-ils"), std::string::npos) << e.what();
  }
}

}  // namespace
