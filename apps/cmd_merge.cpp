// surfdiff merge DIR...: the matrices and summary.json of an ensemble run in shards (--shard K/N).
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "graph/merge.hpp"

namespace surfdiff::app {

namespace {
struct MergeArgs {
  std::vector<std::string> inputs;
  MergeOptions options;
};
}  // namespace

Runner add_merge_command(CLI::App& app) {
  auto args = std::make_shared<MergeArgs>();
  auto* cmd = app.add_subcommand("merge", "Build an ensemble's matrices from shard journals (surfdiff ensemble --shard K/N)");
  cmd->add_option("inputs", args->inputs,
                  "Directories holding journal.shardK-of-N.jsonl files, or journal files")->required();
  cmd->add_option("-o,--output", args->options.output, "Output directory (default: the first input directory)");
  cmd->add_option("--max-listed", args->options.max_listed, "Missing/duplicated pairs named in an error")
      ->capture_default_str();
  return [args]() {
    const MergeSummary s = merge_shards(args->inputs, args->options);
    std::printf("merged %zu journals: %zu of %zu pairs, %zu failed\n", s.journals.size(), s.merged, s.planned, s.failed);
    std::printf("wrote %s/{D_phi,D_sign,G,...}.csv, *_sym.csv, summary.json\n", s.output.c_str());
    return 0;
  };
}

}  // namespace surfdiff::app
