#pragma once
// Programmatic scenes for the fluid tests and the acceptance runner (the same geometry as the
// cases/ folders: tank outline as a closed counter-clockwise polyline, fluid on its left).

#include "common/case.hpp"

namespace fsi::fluid::test {

inline WallSpec tank_outline(double W, double H) {
  WallSpec w;
  w.name = "tank";
  w.points = {{0, 0}, {W, 0}, {W, H}, {0, H}};
  w.closed = true;
  w.fluid_side = "left";
  return w;
}

inline FluidParams default_fluid(double l0) {
  FluidParams f;
  f.l0_m = l0;  // every other parameter: the case defaults (common/case.hpp)
  return f;
}

/// Still water of depth h in a closed W x H tank; probe "bottom" at the bottom centre.
inline Case hydrostatic(double l0, double W = 0.9, double H = 0.508, double h = 0.356, double dt = 1e-4) {
  Case c;
  c.name = "hydrostatic";
  c.time.dt_s = dt;
  c.time.end_s = 2.0;
  c.fluid = default_fluid(l0);
  c.fluid_blocks.push_back({{0, 0}, {W, h}});
  c.walls.push_back(tank_outline(W, H));
  ProbeSpec p;
  p.name = "bottom";
  p.kind = "pressure";
  p.position = Vec2(W / 2, 0.0);
  c.probes.push_back(p);
  return c;
}

/// Koshizuka & Oka (1996) dam break: column L x 2L (L = 0.146 m) in a 4L wide tank.
inline Case dam_break(double l0, double dt = 1e-4) {
  const double L = 0.146;
  Case c;
  c.name = "dam-break";
  c.time.dt_s = dt;
  c.time.end_s = 0.5;
  c.fluid = default_fluid(l0);
  c.fluid_blocks.push_back({{0, 0}, {L, 2 * L}});
  c.walls.push_back(tank_outline(4 * L, 4 * L));
  return c;
}

/// The reference paper's rigid tank (0.9 x 0.508 m, water 0.356 m) rolled 4 deg about the
/// bottom centre at omega = 5.38 rad/s; probe P1 on the roof near the left corner.
inline Case rigid_roll(double l0, double periods = 10.0, double dt = 1e-4) {
  Case c = hydrostatic(l0, 0.9, 0.508, 0.356, dt);
  c.name = "rigid-tank-roll";
  c.motion.kind = "roll";
  c.motion.amplitude_deg = 4.0;
  c.motion.omega_rad_s = 5.38;
  c.motion.pivot = Vec2(0.45, 0.0);
  c.time.end_s = periods * 2.0 * 3.14159265358979 / 5.38;
  ProbeSpec p;
  p.name = "P1";
  p.kind = "pressure";
  p.position = Vec2(0.05, 0.508);
  c.probes.push_back(p);
  return c;
}

}  // namespace fsi::fluid::test
