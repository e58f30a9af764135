#include "apps/commands.hpp"

#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace surfdiff::app {

namespace {
std::vector<std::pair<CLI::App*, Runner>>& registry() {
  static std::vector<std::pair<CLI::App*, Runner>> r;
  return r;
}
void add(CLI::App& app, Runner (*make)(CLI::App&)) {
  const std::size_t before = app.get_subcommands({}).size();
  Runner run = make(app);
  registry().emplace_back(app.get_subcommands({})[before], std::move(run));
}
}  // namespace

void register_commands(CLI::App& app) {
  add(app, add_devices_command);
  add(app, add_surface_command);
  add(app, add_pair_command);
  add(app, add_render_command);
  add(app, add_plot_command);
  add(app, add_view_command);
  add(app, add_ensemble_command);
  add(app, add_merge_command);
}

int run_selected(CLI::App& app) {
  (void)app;
  for (auto& [sub, run] : registry())
    if (sub->parsed()) return run();
  return 2;
}

}  // namespace surfdiff::app
