#pragma once
// Viscous acceleration with the Laplacian model (Koshizuka & Oka 1996):
//   a_visc,i = nu <lap u>_i,   nu = fluid.kinematic_viscosity [m^2/s] (kinematic!)
// over fluid, wall and dummy neighbours (boundary particles carry the wall velocity: no-slip).

#include "fluid/laplacian_model.hpp"

namespace fsi::fluid {

inline Vec2 viscous_acceleration(int i, const Particles& P, const NeighborList& nl, const LaplacianModel& lap,
                                 double nu_m2_s) {
  if (nu_m2_s == 0.0) return Vec2::Zero();
  return nu_m2_s * lap.apply(i, P.x, nl, [&](int j) { return P.v[j]; }, [](int) { return true; });
}

}  // namespace fsi::fluid
