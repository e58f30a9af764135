// The ensemble across MPI ranks: rank 0 deals tiles of the matrix on request and keeps the journal.
// Built as its own library (surfdiff_graph_mpi, links MPI::MPI_CXX); this header needs no mpi.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "graph/ensemble.hpp"     // for EnsembleOptions, EnsembleSummary
#include "graph/interrupter.hpp"  // for Interrupter

namespace surfdiff {

// MPI_Init_thread (funneled: only the thread that made the session calls MPI) and MPI_Finalize.
class MpiSession {
public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ends every rank of the job (MPI_Abort) with exit code `code`.
  [[noreturn]] static void abort(int code);

private:
  int rank_ = 0, size_ = 1;
};

struct MpiEnsembleOptions {
  std::size_t tile = 4;          // tiles of tile × tile members (pairs per tile ≤ tile²); small
                                 // tiles balance better, large ones reuse members more
  bool rank0_computes = true;    // rank 0 also runs a flow graph besides dealing tiles
  std::size_t low_water = 0;     // a rank asks for its next tile when fewer pairs than this wait
                                 // in its queue; 0 = 2 × threads + 2
  double poll_ms = 1.0;          // sleep of the communication loop when nothing happened, ms
};

struct MpiEnsembleSummary {
  int rank = 0, ranks = 1;
  EnsembleSummary local;                 // this rank's own flow graph
  // Filled on rank 0 only:
  std::size_t planned = 0, resumed = 0, computed = 0, failed = 0, tiles = 0;
  bool interrupted = false;
  double wall_s = 0;
  std::vector<std::size_t> pairs_per_rank, tiles_per_rank, members_prepared_per_rank;
};

// Runs the ensemble of `members` on every rank of MPI_COMM_WORLD (call it on all ranks with the
// same members and options, inside an MpiSession). Rank 0 opens DIR/<o.journal_file> (with
// o.resume as a single-process run would, same header), splits the pairs not yet journaled into
// tiles and hands them out on request (TileDealer); each rank computes its tiles on its own
// EnsembleGraph (members prepared lazily, so only the members its tiles name) and sends the
// records to rank 0, which journals them and, if o.write_outputs, writes the same matrices as
// a single-process run plus summary.json. Ranks whose members differ from rank 0's throw.
MpiEnsembleSummary run_mpi_ensemble(std::vector<Structure> members, EnsembleOptions o, const std::string& dir,
                                    std::shared_ptr<ocl::Context> ctx, const MpiEnsembleOptions& m = {},
                                    Interrupter* interrupter = nullptr);

}  // namespace surfdiff
