// Particle generation: counts per kind and layer, spacing to the wall, dummy-layer rule.
#include <gtest/gtest.h>

#include "common/error.hpp"
#include "fluid/particle_generation.hpp"
#include "scenes.hpp"

using namespace fsi::fluid;

TEST(ParticleGeneration, DummyLayersForRadius) {
  fsi::FluidParams f;  // re 2.1 / 3.1 / 2.1 l0
  EXPECT_EQ(dummy_layers_for(f), 2);
  f.re_laplacian = 4.0;
  EXPECT_EQ(dummy_layers_for(f), 3);
  f.dummy_layers = 5;
  EXPECT_EQ(dummy_layers_for(f), 5);
}

// Tank 0.10 x 0.06 m, water 0.04 m, l0 = 0.01 m: 10 x 4 fluid; layer k has 2 (10 + 6) + 4 (2k + 1)
// particles (sides plus filled corner squares).
TEST(ParticleGeneration, CountsAndLayers) {
  fsi::Case c = test::hydrostatic(0.01, 0.10, 0.06, 0.04);
  GenerationReport rep;
  const Particles P = generate_particles(c, &rep);
  EXPECT_EQ(rep.fluid, 40);
  EXPECT_EQ(rep.dummy_layers, 2);
  std::vector<int> per_layer(3, 0);
  for (int i = 0; i < P.size(); ++i)
    if (P.kind[i] != Kind::Fluid) ++per_layer[P.layer[i]];
  EXPECT_EQ(per_layer[0], 36);
  EXPECT_EQ(per_layer[1], 44);
  EXPECT_EQ(per_layer[2], 52);
  EXPECT_EQ(rep.wall, 36);
  EXPECT_EQ(rep.dummy, 96);
  // Every particle at least l0 from every other (an exact lattice), fluid top at 0.035 m.
  double dmin = 1e9, ymax = -1e9;
  for (int i = 0; i < P.size(); ++i) {
    if (P.kind[i] == Kind::Fluid) ymax = std::max(ymax, P.x[i].y());
    for (int j = i + 1; j < P.size(); ++j) dmin = std::min(dmin, (P.x[i] - P.x[j]).norm());
  }
  EXPECT_NEAR(dmin, 0.01, 1e-12);
  EXPECT_NEAR(ymax, 0.035, 1e-12);
  // Wall data: bottom wall particles have normal (0,-1) and length l0; dummies have a wall parent.
  for (int i = 0; i < P.size(); ++i) {
    if (P.kind[i] == Kind::Dummy) {
      ASSERT_GE(P.parent[i], 0);
      EXPECT_EQ(P.kind[P.parent[i]], Kind::Wall);
      EXPECT_LE((P.x[i] - P.x[P.parent[i]]).norm(), (P.layer[i] + 0.01) * 0.01 * std::sqrt(2.0));
    }
    if (P.kind[i] == Kind::Wall && std::abs(P.x[i].y() + 0.005) < 1e-12 && P.x[i].x() > 0 && P.x[i].x() < 0.1) {
      EXPECT_NEAR(P.normal[i].y(), -1.0, 1e-12);
      EXPECT_NEAR(P.length[i], 0.01, 1e-12);
    }
  }
}

TEST(ParticleGeneration, PaperTankAtL0_004) {
  GenerationReport rep;
  generate_particles(test::hydrostatic(0.004), &rep);
  EXPECT_EQ(rep.fluid, 225 * 89);
  // Wall layer: 2 (225 + 127) + 4 corners.
  EXPECT_EQ(rep.wall, 2 * (225 + 127) + 4);
}

TEST(ParticleGeneration, BeamIsAWallAndOverlapsAreRemoved) {
  fsi::Case c = test::hydrostatic(0.01, 0.10, 0.06, 0.04);
  fsi::BeamSpec b;
  b.name = "baffle";
  b.start = {0.05, 0.0};
  b.end = {0.05, 0.03};
  b.fluid_side = "both";
  c.beams.push_back(b);
  GenerationReport rep;
  const Particles P = generate_particles(c, &rep);
  int beam_particles = 0;
  for (int i = 0; i < P.size(); ++i) beam_particles += P.body[i] == 0;
  EXPECT_EQ(beam_particles, 3);
  EXPECT_LT(rep.fluid, 40);  // the fluid on the beam line was dropped
}

TEST(ParticleGeneration, RejectsBadInput) {
  fsi::Case c = test::hydrostatic(0.01, 0.10, 0.06, 0.04);
  c.walls[0].fluid_side = "inside";
  EXPECT_THROW(generate_particles(c), fsi::Error);
}
