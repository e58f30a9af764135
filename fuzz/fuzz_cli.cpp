// libFuzzer target: the surfdiff command line (every subcommand's parser, then option validation).
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"      // for add_*_command
#include "apps/options.hpp"       // for PairCommandOptions, add_pair_options
#include "fuzz/fuzz_support.hpp"  // for expect_clean
#include "nodes/trajectory.hpp"   // for FrameSelection

namespace {

// The input is an argument vector, one argument a line.
std::vector<std::string> arguments(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args;
  std::string cur;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '\n') {
      args.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(char(data[i]));
    }
  }
  if (!cur.empty()) args.push_back(cur);
  return args;
}

// CLI11 wants argv in reverse order for parse(std::vector<std::string>&).
void parse(CLI::App& app, std::vector<std::string> args) {
  const std::vector<std::string> given = args;
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError&) {
    // Rejected command lines (and --help, --version) end here; main() turns them into app.exit().
  } catch (const std::out_of_range& e) {
    // A flag's value beyond 64 bits (CLI11's stoll): main() reports it naming the argument. A
    // message that cannot name one (its fallback, "the command line: ...") is a finding.
    if (surfdiff::app::out_of_range_message(given, e).rfind("the command line: ", 0) == 0) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::vector<std::string> args = arguments(data, size);
  if (args.size() > 64) return 0;
  // The whole command line as main() builds it (the runners are not run: they read files).
  surfdiff::fuzz::expect_clean([&] {
    CLI::App app{"surfdiff"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "surfdiff");
    // Each runner owns the storage its subcommand's options write into (main() keeps them in
    // the registry of apps/commands.cpp); they must outlive the parse.
    const std::vector<surfdiff::app::Runner> runners = {
        surfdiff::app::add_devices_command(app), surfdiff::app::add_surface_command(app),
        surfdiff::app::add_pair_command(app), surfdiff::app::add_ensemble_command(app)};
    parse(app, args);
  });
  // The pair options and their validation (PairCommandOptions::resolve), as pair and ensemble do.
  surfdiff::fuzz::expect_clean([&] {
    CLI::App app{"pair options"};
    surfdiff::app::PairCommandOptions o;
    surfdiff::app::add_pair_options(app, o);
    app.allow_extras();
    parse(app, args);
    (void)o.resolve();
  });
  // --frames values.
  for (const std::string& a : args)
    surfdiff::fuzz::expect_clean([&] {
      const surfdiff::FrameSelection f = surfdiff::FrameSelection::parse(a);
      (void)f.resolve(1000, "fuzz");
      if (surfdiff::FrameSelection::parse(f.str()).str() != f.str()) std::abort();
    });
  return 0;
}
