// surfdiff: compares molecular surfaces of protein ensembles (see README.md).
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "nodes/error.hpp"
#include "opencl/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"surfdiff: compare the molecular surfaces of protein ensembles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "surfdiff 0.1.0");
  surfdiff::app::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return surfdiff::app::run_selected(app);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surfdiff: error: %s\n", e.what());
    return 1;
  }
}
