#pragma once
// Particle generation from the scene geometry (tank frame = inertial frame at t = 0).
//
// Conventions (so that particle counts equal area / l0^2 and lattices line up):
// - A fluid block [min, max] is filled with particles at min + (i + 1/2, j + 1/2) l0; each
//   particle stands for an l0 x l0 cell, so the free surface of a still block is at max.y.
//   With surface_slope s, particles above y = max.y + s (x - x_mid) are left out (free decay).
// - A wall polyline (or a beam, as a straight wall) is the physical wall surface. Each segment of
//   length L gets particles per layer at arc length (i + 1/2) l0 from its lower (then left) end,
//   a remainder under l0 going to the last column (particle_generation.cpp, Columns), offset by
//   (k + 1/2) l0 along the outward normal (away from the fluid): k = 0 is the wall layer, k >= 1
//   the dummy layers. At a vertex whose outer side is convex, the corner square is filled with
//   v + (a + 1/2) l0 n1 + (b + 1/2) l0 n2 (layer max(a, b)), exact for right angles.
//   fluid_side = "both" (thin baffle): a single row of wall particles on the line, no dummies.
// - Boundary points closer than l0/2 to an already accepted one are dropped (lower layers win),
//   and fluid particles closer than l0/2 to a boundary particle are dropped.
// - Each dummy takes its pressure from the nearest wall-layer particle (its parent).
// - Each wall-layer particle stores its outward normal and represented length (the coupling needs
//   both; corner particles get the bisector normal and length 0).
// Particle order: fluid first (block by block, row-major), then boundary by layer.

#include <string>

#include "common/case.hpp"
#include "fluid/particles.hpp"

namespace fsi::fluid {

/// Number of dummy layers behind the wall layer: enough that a wall particle has a full
/// number-density neighbourhood (re_n) and a fluid particle at l0/2 from the wall layer a full
/// Laplacian neighbourhood: ceil(max(re_n, re_lap - 1/2, re_grad)) - 1 (radii in l0), at least 2.
/// `fluid.dummy_layers` > 0 overrides.
int dummy_layers_for(const FluidParams& fp);

/// Particle rows of a two-sided elastic plate (`beam.fluid_side = "both"`) of this thickness:
/// round(thickness / l0), but at least 2 and at least floor(largest kernel radius in l0), so that
/// the fluid on the two sides lies more than every kernel radius apart (no number density,
/// pressure or viscosity through the plate). The plate's wetted faces are rows l0 / 2 either side
/// of the beam line: thicker than the beam when the thickness is under floor(re) l0 (documented
/// in docs/case-format.md).
int plate_rows(const FluidParams& fp, double thickness_m);

struct GenerationReport {
  int fluid = 0, wall = 0, dummy = 0;
  int dummy_layers = 0;
};

/// Builds all particles of the scene. Beams are treated as rigid straight walls (body = beam
/// index). Throws fsi::Error on an empty scene or degenerate geometry.
Particles generate_particles(const Case& c, GenerationReport* report = nullptr);

}  // namespace fsi::fluid
