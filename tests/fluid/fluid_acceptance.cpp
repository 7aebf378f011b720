// fsi_fluid_acceptance: the fluid solver's acceptance runs (minutes, not CI).
//   fsi_fluid_acceptance hydrostatic --l0 0.004 [--settle 1 --measure 1]
//   fsi_fluid_acceptance dam-break --l0 0.004
//   fsi_fluid_acceptance roll --l0 0.004 [--periods 10]
//   fsi_fluid_acceptance bench --l0 0.004 [--steps 300]   (rolling tank, ms per step per phase)
// Scenes are built in code (scenes.hpp) with the same geometry as the cases/ folders.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <omp.h>

#include "common/error.hpp"
#include "fluid/validation.hpp"
#include "scenes.hpp"

using namespace fsi::fluid;

int main(int argc, char** argv) {
  CLI::App app{"fluid acceptance runs"};
  std::string scene;
  double l0 = 0.004, settle = 1.0, measure = 1.0, periods = 10.0, dt = 1e-4, tol = -1;
  long steps = 300;
  int threads = 2;
  std::string pre, grad, kernel;
  double re_lap = -1, gamma = -1;
  app.add_option("scene", scene, "hydrostatic | dam-break | roll | bench")->required();
  app.add_option("--l0", l0);
  app.add_option("--dt", dt);
  app.add_option("--settle", settle);
  app.add_option("--measure", measure);
  app.add_option("--periods", periods);
  app.add_option("--steps", steps);
  app.add_option("--threads", threads);
  app.add_option("--tol", tol);
  app.add_option("--pre", pre);
  app.add_option("--grad", grad);
  app.add_option("--kernel", kernel);
  app.add_option("--re-lap", re_lap);
  app.add_option("--gamma", gamma);
  CLI11_PARSE(app, argc, argv);
  const auto tune = [&](fsi::Case& c) {
    c.fluid->threads = threads;
    if (tol > 0) c.fluid->ppe_tolerance = tol;
    if (!pre.empty()) c.fluid->ppe_preconditioner = pre;
    if (!grad.empty()) c.fluid->pressure_gradient = grad;
    if (!kernel.empty()) c.fluid->kernel = kernel;
    if (re_lap > 0) c.fluid->re_laplacian = re_lap;
    if (gamma >= 0) c.fluid->gamma = gamma;
  };
  try {
    if (scene == "hydrostatic") {
      fsi::Case c = test::hydrostatic(l0, 0.9, 0.508, 0.356, dt);
      tune(c);
      const HydrostaticResult r = check_hydrostatic(c, "bottom", settle, measure);
      std::printf("%s\n", r.report().c_str());
      return r.pass ? 0 : 1;
    }
    if (scene == "dam-break") {
      fsi::Case c = test::dam_break(l0, dt);
      tune(c);
      const DamBreakResult r = check_dam_break(c);
      std::printf("%s\n", r.report().c_str());
      return r.pass ? 0 : 1;
    }
    if (scene == "roll" || scene == "bench") {
      fsi::Case c = test::rigid_roll(l0, periods, dt);
      tune(c);
      if (scene == "bench") c.time.end_s = static_cast<double>(steps) * dt;
      const RollResult r = check_rigid_roll(c);
      std::printf("%s\n", r.report().c_str());
      return r.pass ? 0 : 1;
    }
    std::fprintf(stderr, "unknown scene '%s'\n", scene.c_str());
    return 2;
  } catch (const fsi::Error& e) {
    std::fprintf(stderr, "[fluid] error: %s\n", e.what());
    return 1;
  }
}
