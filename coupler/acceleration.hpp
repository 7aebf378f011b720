#pragma once
// Acceleration of the implicit scheme's fixed-point iterations on the interface displacement
// (coupling.scheme = "implicit", coupling.acceleration): within a window the coupler iterates
// x -> H(x), H = the fluid advanced with the interface at x, then the structure under the
// resulting loads, until |H(x) - x| / |H(x)| < coupling.tolerance. Plain iteration diverges
// when the fluid's added mass exceeds the structure's; these make it converge.
//   - "aitken": dynamic relaxation x+ = x + omega r, r = H(x) - x, omega updated from the last
//     two residuals (Irons & Tuck 1969; Kuettler & Wall 2008, Comput. Mech. 43), the first of
//     each window coupling.relaxation. Safeguard: when H returns exactly what it returned for
//     the last iterate, omega is kept. The fluid clamps negative pressure to zero, so an iterate
//     that moves the wall away from the water too fast gets no load at all, and the next one,
//     if it is in tension too, the same answer: on that flat part of H the secant gives
//     omega = 1, "jump to H", which lands back on the structure's unloaded answer, far outside,
//     and the cycle repeats with a slightly smaller omega (measured in the paper's tank at
//     l0 = 0.02 m with structure.window_load = "constant": windows cycling 4 times through the
//     same unloaded answer; docs/stability.md, "The window load"). But where H returns the same
//     answer for the window's first two iterates (the whole interface in tension from the
//     first iterate on), the third iterate is that answer itself: if the unloaded beams
//     leave the water in tension too, it is the fixed point (the paper's tank after the roll's
//     impulsive start: 3 passes instead of 14).
//   - "iqn-ils": interface quasi-Newton with an inverse Jacobian from a least-squares model
//     (Degroote, Bathe & Vierendeels 2009, Comput. Struct. 87): with the differences of the
//     residuals V = [dr_i] and of the outputs W = [dH_i] of this window's iterations (and of the
//     last coupling.reused_windows windows), c = argmin |V c + r| and x+ = H(x) + W c; the first
//     iteration with no columns relaxes by coupling.relaxation. A column less than 1 % of whose
//     norm is independent of the newer columns (|R_cc| < 0.01 |v_c|) is dropped (the QR2 filter
//     of Haelterman et al. 2016, Comput. Struct. 171), one at a time, and the oldest go beyond
//     as many columns as unknowns. On a linear H of dimension n the model is exact after n
//     secant pairs, so the (n + 2)-th evaluation has converged (it is then GMRES on the
//     interface equation; tests/coupler/test_acceleration.cpp).
// Both act on the whole interface vector (every node's ux, uy, rotation); IQN-ILS on it scaled
// by per-entry weights (set_weights: the coupler gives rotations the length by which they move
// the wall's particles, InterfaceMapping::rotation_lever), since its least squares compare
// entries of different units.

#include <Eigen/Dense>
#include <deque>
#include <memory>
#include <string>
#include <vector>

namespace fsi::coupling {

class FixedPointAcceleration {
public:
  virtual ~FixedPointAcceleration() = default;
  /// A new window starts (its first iterate is the caller's predictor).
  virtual void start_window() = 0;
  /// Given the iterate x and its image h = H(x), overwrites x with the next iterate.
  virtual void next(std::vector<double>& x, const std::vector<double>& h) = 0;
};

/// "aitken" or "iqn-ils" (coupling.acceleration); relaxation = coupling.relaxation, reused =
/// coupling.reused_windows (iqn-ils only).
std::unique_ptr<FixedPointAcceleration> make_acceleration(const std::string& name, double relaxation,
                                                          int reused_windows);

class AitkenRelaxation final : public FixedPointAcceleration {
public:
  explicit AitkenRelaxation(double omega0) : omega0_(omega0) {}
  void start_window() override;
  void next(std::vector<double>& x, const std::vector<double>& h) override;

private:
  double omega0_, omega_ = 0.0;
  std::vector<double> r_prev_, h_prev_;
  bool second_pass_ = false;  ///< the next call compares the window's first two answers
};

class IqnIls final : public FixedPointAcceleration {
public:
  IqnIls(double omega0, int reused_windows) : omega0_(omega0), reused_(reused_windows) {}
  void start_window() override;
  void next(std::vector<double>& x, const std::vector<double>& h) override;
  /// Columns in the model now (this window's and the reused ones).
  int columns() const;
  /// Scale of every entry (empty: 1): the model is built on w x.
  void set_weights(std::vector<double> w) { w_ = std::move(w); }

private:
  struct Window {
    std::deque<Eigen::VectorXd> dr, dh;  ///< newest first
  };
  double omega0_;
  int reused_;
  std::deque<Window> windows_;  ///< front: this window
  Eigen::VectorXd r_prev_, h_prev_;
  bool have_prev_ = false;
  std::vector<double> w_;
};

}  // namespace fsi::coupling
