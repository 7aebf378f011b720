#pragma once
// Shared fixtures of the structure tests: the reference paper's tank walls (Table 1 of
// /work/shared/seed/000_92967aad53020aa4.txt: E = 40 GPa, 1800 kg/m^3, t = 4 mm, per metre of
// width; roof l = 0.9 m with 229 elements, lateral wall l = 0.508 m with 126 elements) and the
// analytic Euler-Bernoulli results used as expected values.

#include "common/case.hpp"
#include "structure/frame_model.hpp"

#include <cmath>
#include <string>

namespace fsi::structure::test {

constexpr double kRoofLength = 0.9, kWallLength = 0.508;
constexpr int kRoofElements = 229, kWallElements = 126;

/// A horizontal beam from (0, 0) to (length, 0) with the paper's wall section.
inline BeamSpec paper_beam(const std::string& name, double length, int elements, Support start,
                           Support end) {
  BeamSpec b;
  b.name = name;
  b.start = {0.0, 0.0};
  b.end = {length, 0.0};
  b.thickness_m = 0.004;
  b.width_m = 1.0;
  b.youngs_modulus_pa = 40e9;
  b.density_kg_m3 = 1800.0;
  b.elements = elements;
  b.support_start = start;
  b.support_end = end;
  return b;
}

inline FrameModel single_beam(double length, int elements, Support start, Support end) {
  return FrameModel({paper_beam("beam", length, elements, start, end)});
}

inline double ei(const BeamSpec& b) { return b.youngs_modulus_pa * b.inertia(); }

/// Euler-Bernoulli natural frequency [Hz]: f = (beta l)^2 / (2 pi l^2) sqrt(EI / rho A)
/// (e.g. Blevins, Formulas for Natural Frequency and Mode Shape, Table 8-1).
inline double beam_frequency_hz(const BeamSpec& b, double beta_l) {
  const double l = b.length();
  return beta_l * beta_l / (2.0 * M_PI * l * l) * std::sqrt(ei(b) / b.mass_per_length());
}

/// (beta l) of simply supported (n pi) and clamped-clamped (roots of cos x cosh x = 1) beams;
/// the clamped-clamped roots are also those of the free-free elastic modes.
inline double beta_l_pinned(int mode) { return mode * M_PI; }
inline double beta_l_clamped(int mode) {
  static const double r[] = {4.730040744862704, 7.853204624095838, 10.995607838001671,
                             14.137165491257464};
  return r[mode - 1];
}

}  // namespace fsi::structure::test
