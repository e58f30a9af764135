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
  app::EnsembleCommandOptions ensemble;
  bool rank0_idle = false;
  MpiEnsembleOptions mpi;
};

int run(Args& a, const MpiSession& mpi) {
  EnsembleOptions o;
  std::vector<Structure> members = a.ensemble.resolve(o);
  o.progress = o.progress && mpi.rank() == 0;
  a.mpi.rank0_computes = !a.rank0_idle;

  auto ctx = app::opencl_context(a.ensemble.options.surface.device);
  Interrupter interrupter;
  Interrupter::install_signal_handlers(&interrupter);
  const MpiEnsembleSummary s = run_mpi_ensemble(std::move(members), o, a.ensemble.output, ctx, a.mpi, &interrupter);
  Interrupter::install_signal_handlers(nullptr);
  if (mpi.rank() != 0) return s.interrupted ? 128 + Interrupter::last_signal() : 0;

  std::printf("%d ranks, %zu pairs planned in %zu tiles: %zu computed now, %zu from the journal, %zu failed\n", s.ranks,
              s.planned, s.tiles, s.computed, s.resumed, s.failed);
  std::printf("wall %.1f s, %.2f pairs/s; pairs per rank:", s.wall_s, s.wall_s > 0 ? double(s.computed) / s.wall_s : 0.0);
  for (std::size_t p : s.pairs_per_rank) std::printf(" %zu", p);
  std::printf("; members prepared per rank:");
  for (std::size_t p : s.members_prepared_per_rank) std::printf(" %zu", p);
  std::printf("\nwrote %s/{D_phi,D_sign,G,...}.csv, *_sym.csv, summary.json, journal.jsonl\n", a.ensemble.output.c_str());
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
  app::add_ensemble_options(app, a.ensemble, true);
  app.add_option("--tile", a.mpi.tile, "Tiles of N x N members are the unit of work a rank asks for")->capture_default_str();
  app.add_flag("--rank0-idle", a.rank0_idle, "Rank 0 only deals tiles and journals (computes nothing)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = mpi.rank() == 0 ? app.exit(e) : (e.get_exit_code() == 0 ? 0 : 2);
    if (code != 0) MpiSession::abort(code);
    return 0;
  } catch (const std::out_of_range& e) {
    if (mpi.rank() == 0)
      std::fprintf(stderr, "surfdiff-mpi: error: %s (see --help)\n",
                   app::out_of_range_message(std::vector<std::string>(argv + 1, argv + argc), e).c_str());
    MpiSession::abort(static_cast<int>(CLI::ExitCodes::ConversionError));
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
