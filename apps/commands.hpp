// The subcommands of the surfdiff command line, one file each (cmd_<name>.cpp).
#pragma once

#include <functional>
#include <string>

namespace CLI {
class App;
}

namespace surfdiff::app {

// Adds every subcommand to app.
void register_commands(CLI::App& app);
// Runs the subcommand that was parsed; returns the exit code.
int run_selected(CLI::App& app);

// Each cmd_<name>.cpp defines one of these: it adds its subcommand and returns its runner.
using Runner = std::function<int()>;
Runner add_devices_command(CLI::App& app);
Runner add_surface_command(CLI::App& app);
Runner add_pair_command(CLI::App& app);
Runner add_render_command(CLI::App& app);
Runner add_plot_command(CLI::App& app);
Runner add_view_command(CLI::App& app);
Runner add_ensemble_command(CLI::App& app);
Runner add_merge_command(CLI::App& app);

}  // namespace surfdiff::app
