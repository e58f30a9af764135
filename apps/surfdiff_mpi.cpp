// surfdiff-mpi: `surfdiff ensemble` across MPI ranks (mpirun -np K surfdiff-mpi INPUTS -o DIR ...).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/options.hpp"
#include "graph/ensemble_inputs.hpp"
#include "graph/mpi_ensemble.hpp"
#include "nodes/error.hpp"
#include "opencl/context.hpp"

namespace {

using namespace surfdiff;

struct Args {
  std::vector<std::string> inputs;
  std::string output, pairs = "all", topology, frames = "::";
  int threads = 0;
  std::size_t max_in_flight = 0, member_cache = 0;
  double memory_mb = 2048;
  bool resume = false, save_pairs = false, quiet = false, rank0_idle = false;
  MpiEnsembleOptions mpi;
  app::PairCommandOptions options;
};

void parse_pairs(const std::string& text, const std::vector<Structure>& members, EnsembleOptions& o) {
  if (text == "all") return void(o.pairs = PairSelection::All);
  if (text == "upper") return void(o.pairs = PairSelection::Upper);
  if (text.rfind("against=", 0) == 0) {
    const std::string who = text.substr(8);
    o.pairs = PairSelection::Against;
    for (std::size_t i = 0; i < members.size(); ++i)
      if (members[i].label == who || members[i].path == who) return void(o.against = i);
    if (!who.empty() && who.find_first_not_of("0123456789") == std::string::npos &&
        std::strtoul(who.c_str(), nullptr, 10) < members.size())
      return void(o.against = std::strtoul(who.c_str(), nullptr, 10));
    throw InputError("--pairs", "against=" + who + ": no member has that label, path or index");
  }
  throw InputError("--pairs", "expected all, upper or against=MEMBER (got '" + text + "')");
}

int run(Args& a, const MpiSession& mpi) {
  EnsembleOptions o;
  o.pair = a.options.resolve();
  EnsembleInputOptions in;
  in.structure = o.pair.structure;
  in.topology = a.topology;
  in.frames = a.frames;
  std::vector<Structure> members = collect_members(a.inputs, in);
  if (members.size() < 2 && a.pairs != "all") throw InputError("ensemble", "needs at least two members");
  parse_pairs(a.pairs, members, o);
  if (a.threads < 0) throw InputError("--threads", "must be >= 0");
  if (!(a.memory_mb > 0)) throw InputError("--memory-budget", "must be > 0 MB");
  o.threads = a.threads;
  o.max_in_flight = a.max_in_flight;
  o.member_cache = a.member_cache;
  o.memory_budget_mb = a.memory_mb;
  o.resume = a.resume;
  o.save_pairs = a.save_pairs;
  o.progress = !a.quiet && mpi.rank() == 0;
  a.mpi.rank0_computes = !a.rank0_idle;

  auto ctx = app::opencl_context(a.options.surface.device);
  Interrupter interrupter;
  Interrupter::install_signal_handlers(&interrupter);
  const MpiEnsembleSummary s = run_mpi_ensemble(std::move(members), o, a.output, ctx, a.mpi, &interrupter);
  Interrupter::install_signal_handlers(nullptr);
  if (mpi.rank() != 0) return s.interrupted ? 128 + Interrupter::last_signal() : 0;

  std::printf("%d ranks, %zu pairs planned in %zu tiles: %zu computed now, %zu from the journal, %zu failed\n", s.ranks,
              s.planned, s.tiles, s.computed, s.resumed, s.failed);
  std::printf("wall %.1f s, %.2f pairs/s; pairs per rank:", s.wall_s, s.wall_s > 0 ? double(s.computed) / s.wall_s : 0.0);
  for (std::size_t p : s.pairs_per_rank) std::printf(" %zu", p);
  std::printf("; members prepared per rank:");
  for (std::size_t p : s.members_prepared_per_rank) std::printf(" %zu", p);
  std::printf("\nwrote %s/{D_phi,D_sign,G,...}.csv, *_sym.csv, summary.json, journal.jsonl\n", a.output.c_str());
  if (s.interrupted) {
    std::fprintf(stderr, "surfdiff-mpi: interrupted after %zu pairs; resume with --resume\n", s.computed);
    return 128 + (Interrupter::last_signal() ? Interrupter::last_signal() : 15);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  CLI::App app{"surfdiff-mpi: all-pairs ensemble comparison across MPI ranks (run it under mpirun)"};
  app.set_version_flag("--version", "surfdiff-mpi 0.1.0");
  Args a;
  app.add_option("inputs", a.inputs, "Structure files, directories, lists (.txt), multi-model files, trajectories")->required();
  app.add_option("-o,--output", a.output, "Output directory (rank 0 writes it)")->required();
  app.add_option("--pairs", a.pairs, "all | upper | against=MEMBER")->capture_default_str();
  app.add_option("--threads", a.threads, "Pair chains at once per rank (0 = all cores)")->capture_default_str();
  app.add_option("--max-in-flight", a.max_in_flight, "Pairs in flight per rank at most (0 = from --memory-budget)");
  app.add_option("--member-cache", a.member_cache, "Members kept in memory per rank (0 = from --memory-budget)");
  app.add_option("--memory-budget", a.memory_mb, "Memory per rank for products and pairs in flight, MB")->capture_default_str();
  app.add_option("--tile", a.mpi.tile, "Tiles of N x N members are the unit of work a rank asks for")->capture_default_str();
  app.add_flag("--rank0-idle", a.rank0_idle, "Rank 0 only deals tiles and journals (computes nothing)");
  app.add_flag("--resume", a.resume, "Continue from DIR/journal.jsonl (of an MPI or a single-process run)");
  app.add_flag("--save-pairs", a.save_pairs, "Also write DIR/pairs/<s>_<t>/ for every pair");
  app.add_option("--topology", a.topology, "Topology PDB for trajectory inputs");
  app.add_option("--frames", a.frames, "Trajectory frames start:stop:step")->capture_default_str();
  app.add_flag("-q,--quiet", a.quiet, "No progress output");
  app::add_pair_options(app, a.options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = mpi.rank() == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
    if (code != 0) MpiSession::abort(code);
    return 0;
  }
  try {
    return run(a, mpi);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "surfdiff-mpi: error%s: %s\n",
                 mpi.rank() == 0 ? "" : (" on rank " + std::to_string(mpi.rank())).c_str(), e.what());
    std::fflush(stderr);
    MpiSession::abort(1);
  }
}
