#include "coupler/acceleration.hpp"

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace fsi::coupling {

namespace {
/// A column is kept if at least this fraction of its norm is independent of the newer columns
/// (the QR2 filter of Haelterman et al. 2016 with preCICE's usual limit).
constexpr double kFilter = 1e-2;
}  // namespace

std::unique_ptr<FixedPointAcceleration> make_acceleration(const std::string& name, double relaxation,
                                                          int reused_windows) {
  if (name == "aitken") return std::make_unique<AitkenRelaxation>(relaxation);
  if (name == "iqn-ils") return std::make_unique<IqnIls>(relaxation, reused_windows);
  FSI_FAIL("coupling.acceleration: unknown method '" << name << "'; valid choices are: aitken, iqn-ils");
}

void AitkenRelaxation::start_window() {
  omega_ = omega0_;
  r_prev_.clear();
  h_prev_.clear();
  second_pass_ = false;
}

void AitkenRelaxation::next(std::vector<double>& x, const std::vector<double>& h) {
  const std::size_t m = x.size();
  std::vector<double> r(m);
  for (std::size_t i = 0; i < m; ++i) r[i] = h[i] - x[i];
  const bool have = !r_prev_.empty();
  const bool flat = have && h == h_prev_;
  if (flat && second_pass_) {  // header: H the same for the window's first two iterates: try H itself
    omega_ = 1.0;
  } else if (have && !flat) {  // omega = -omega (r_prev . dr) / |dr|^2 (header: kept on a flat H)
    double num = 0.0, den = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      const double dr = r[i] - r_prev_[i];
      num += r_prev_[i] * dr;
      den += dr * dr;
    }
    if (den > 0.0) omega_ = -omega_ * num / den;
  }
  for (std::size_t i = 0; i < m; ++i) x[i] += omega_ * r[i];
  r_prev_ = std::move(r);
  h_prev_ = h;
  second_pass_ = !have;
}

void IqnIls::start_window() {
  have_prev_ = false;
  windows_.emplace_front();
  while (static_cast<int>(windows_.size()) > reused_ + 1) windows_.pop_back();
}

int IqnIls::columns() const {
  int c = 0;
  for (const auto& w : windows_) c += static_cast<int>(w.dr.size());
  return c;
}

void IqnIls::next(std::vector<double>& x, const std::vector<double>& h) {
  if (windows_.empty()) start_window();
  const auto m = static_cast<Eigen::Index>(x.size());
  const Eigen::VectorXd w = w_.empty() ? Eigen::VectorXd(Eigen::VectorXd::Ones(m)) : Eigen::VectorXd(Eigen::VectorXd::Map(w_.data(), m));
  const Eigen::VectorXd hv = w.cwiseProduct(Eigen::VectorXd::Map(h.data(), m));
  Eigen::VectorXd xv = w.cwiseProduct(Eigen::VectorXd::Map(x.data(), m));
  const Eigen::VectorXd r = hv - xv;
  if (have_prev_) {
    windows_.front().dr.push_front(r - r_prev_);
    windows_.front().dh.push_front(hv - h_prev_);
  }
  r_prev_ = r;
  h_prev_ = hv;
  have_prev_ = true;
  // No more columns than unknowns: beyond that they are dependent; the oldest go.
  while (columns() > m) {
    auto it = std::find_if(windows_.rbegin(), windows_.rend(), [](const Window& w) { return !w.dr.empty(); });
    it->dr.pop_back();
    it->dh.pop_back();
  }
  // The model's columns, newest first (this window's, then the reused ones), after the QR2
  // filter: a (nearly) dependent column is dropped and the model built again.
  std::vector<std::pair<std::size_t, std::size_t>> at;  // (window, position)
  Eigen::MatrixXd V;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  for (;;) {
    at.clear();
    for (std::size_t w = 0; w < windows_.size(); ++w)
      for (std::size_t k = 0; k < windows_[w].dr.size(); ++k) at.emplace_back(w, k);
    const auto n = static_cast<Eigen::Index>(at.size());
    if (n == 0) break;
    V.resize(m, n);
    for (Eigen::Index c = 0; c < n; ++c) V.col(c) = windows_[at[c].first].dr[at[c].second];
    qr.compute(V);
    const Eigen::VectorXd d = qr.matrixQR().diagonal().cwiseAbs().head(n);
    Eigen::Index bad = -1;  // |R_cc| against the column's own norm: what is new in it
    for (Eigen::Index c = 0; c < n && bad < 0; ++c)
      if (!(d[c] > kFilter * V.col(c).norm())) bad = c;
    if (bad < 0 || n == 1) break;
    auto& win = windows_[at[bad].first];
    win.dr.erase(win.dr.begin() + static_cast<long>(at[bad].second));
    win.dh.erase(win.dh.begin() + static_cast<long>(at[bad].second));
  }
  const auto n = static_cast<Eigen::Index>(at.size());
  if (n == 0 || !(qr.matrixQR().diagonal().cwiseAbs().maxCoeff() > 0.0)) {
    xv += omega0_ * r;  // no model yet, or no information (the residual did not change): relax
  } else {
    Eigen::MatrixXd W(m, n);
    for (Eigen::Index c = 0; c < n; ++c) W.col(c) = windows_[at[c].first].dh[at[c].second];
    xv = hv + W * qr.solve(Eigen::VectorXd(-r));
  }
  Eigen::VectorXd::Map(x.data(), m) = xv.cwiseQuotient(w);
}

}  // namespace fsi::coupling
