#include "common/case.hpp"

#include "common/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace fsi {

namespace {
long checked_ratio(double a, double b, const char* what) {
  const double r = a / b;
  const long n = std::lround(r);
  FSI_CHECK(std::abs(r - static_cast<double>(n)) < 1e-6 * std::max(1.0, r),
            what << " (" << a << " s) must be a whole number of time.dt (" << b
                 << " s); change it to " << std::max(1L, n) * b << " s");
  return n;
}
}  // namespace

long TimeParams::steps() const { return checked_ratio(end_s, dt_s, "time.end"); }

long TimeParams::output_every() const {
  return std::max(1L, checked_ratio(output_interval_s, dt_s, "time.output_interval"));
}

long TimeParams::checkpoint_every() const {
  if (checkpoint_interval_s <= 0.0) return 0;
  return std::max(1L, checked_ratio(checkpoint_interval_s, dt_s, "time.checkpoint_interval"));
}

const char* to_string(Support s) {
  switch (s) {
  case Support::Clamped: return "clamped";
  case Support::Pinned: return "pinned";
  case Support::Free: return "free";
  }
  return "?";
}

double LoadSpec::factor(double t) const {
  if (time == "step") return t >= t0_s ? 1.0 : 0.0;
  if (time == "harmonic") return std::sin(2.0 * M_PI * frequency_hz * t);
  return 1.0;
}

std::vector<AddedMassEstimate> added_mass_estimates(const Case& c) {
  std::vector<AddedMassEstimate> out;
  if (!c.fluid) return out;
  const double reach = c.fluid->l0_m * 3.0;  // a beam this close to a block is beside it
  for (const BeamSpec& b : c.beams) {
    AddedMassEstimate e;
    e.beam = b.name;
    const double gap = 0.5 * b.thickness_m + reach;
    constexpr int samples = 1000;
    for (int i = 0; i < samples; ++i) {
      const Vec2 x = b.start + (i + 0.5) / samples * (b.end - b.start);
      for (const FluidBlock& fb : c.fluid_blocks) {
        if (x.x() >= fb.min.x() - gap && x.x() <= fb.max.x() + gap && x.y() >= fb.min.y() - gap &&
            x.y() <= fb.top_max()) {
          e.wetted_length_m += b.length() / samples;
          break;
        }
      }
    }
    e.ratio = c.fluid->density_kg_m3 * e.wetted_length_m / (b.density_kg_m3 * b.thickness_m);
    out.push_back(e);
  }
  return out;
}

std::pair<std::string, std::string> choose_scheme(const Case& c) {
  const auto est = added_mass_estimates(c);
  const AddedMassEstimate* worst = nullptr;
  for (const auto& e : est)
    if (!worst || e.ratio > worst->ratio) worst = &e;
  if (!worst) return {"weak", "no elastic beam beside the fluid: weak"};
  // The weak scheme's margin shrinks with the window: the structure answers k fluid steps late.
  // Measured on the paper's tank (ratio 49): k = 1 holds, k = 2 pumps the walls' energy tenfold,
  // k = 5 and 10 diverge (docs/stability.md, "k > 1"); so the ratio counts k times.
  const int k = std::max(1, c.coupling.k);
  const double load = worst->ratio * k;
  const bool implicit = load > kAutoImplicitRatio;
  std::ostringstream why;
  why.precision(3);
  why << "added-mass ratio rho_f L_wet / (rho_s t) of beam \"" << worst->beam << "\" = " << worst->ratio
      << " (L_wet = " << worst->wetted_length_m << " m)";
  if (k > 1) why << " times coupling.k = " << k << ": " << load;
  why << " " << (implicit ? ">" : "<=") << " " << kAutoImplicitRatio << ": " << (implicit ? "implicit" : "weak");
  return {implicit ? "implicit" : "weak", why.str()};
}

const BeamSpec& Case::beam(const std::string& beam_name) const {
  for (const auto& b : beams)
    if (b.name == beam_name) return b;
  FSI_FAIL("no beam named \"" << beam_name << "\" in " << file);
}

}  // namespace fsi
