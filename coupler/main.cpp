// fsi-coupler: `launch` runs a scene with the processes it needs (used by ./fsi run).
#include "common/error.hpp"
#include "coupler/launch.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"fsi-coupler: launcher and (with the coupling issue) fluid-structure coupler"};
  app.require_subcommand(1);
  fsi::LaunchOptions opt;
  auto* launch = app.add_subcommand("launch", "run a scene with the processes it needs");
  launch->add_option("case", opt.case_path, "case folder (or case.toml)")->required();
  launch->add_option("--out", opt.out_dir, "results folder")->required();
  launch->add_option("--set", opt.overrides, "override a case key: KEY=VALUE")->take_all();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return fsi::launch(opt);
  } catch (const fsi::Error& e) {
    std::cerr << "[launch] error: " << e.what() << std::endl;
    return 1;
  }
}
