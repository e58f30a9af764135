// surfdiff: compares molecular surfaces of protein ensembles (see README.md).
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "graph/heap_reuse.hpp"
#include "nodes/error.hpp"
#include "opencl/error.hpp"

int main(int argc, char** argv) {
  surfdiff::keep_freed_blocks_for_reuse();  // before any thread: freed lattices reused, not faulted in again
  CLI::App app{"surfdiff: compare the molecular surfaces of protein ensembles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "surfdiff 0.1.0");
  surfdiff::app::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, like every other error (CLI11 would add a second "Run with --help" line).
    std::fprintf(stderr, "surfdiff: error: %s (see --help)\n", e.what());
    return e.get_exit_code();
  } catch (const std::out_of_range& e) {
    const std::string message = surfdiff::app::out_of_range_message(std::vector<std::string>(argv + 1, argv + argc), e);
    std::fprintf(stderr, "surfdiff: error: %s (see --help)\n", message.c_str());
    return static_cast<int>(CLI::ExitCodes::ConversionError);
  }
  try {
    return surfdiff::app::run_selected(app);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surfdiff: error: %s\n", e.what());
    return 1;
  }
}
