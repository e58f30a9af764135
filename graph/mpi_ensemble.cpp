#include "graph/mpi_ensemble.hpp"

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <condition_variable>
#include <deque>
#include <list>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>
#include <tbb/flow_graph.h>

#include "graph/journal.hpp"
#include "graph/merge.hpp"
#include "graph/pair_plan.hpp"
#include "graph/progress.hpp"
#include "graph/shard.hpp"
#include "nodes/error.hpp"

namespace surfdiff {

using nlohmann::json;

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

void MpiSession::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

namespace {

enum Tag : int { kRequest = 1, kTile = 2, kResult = 3, kDone = 4 };

// One rank's own flow graph, fed through a queue of pairs; finished records collect in an outbox.
// The graph runs on its own thread; the thread that owns the MPI session only moves messages.
class LocalRank {
public:
  LocalRank(std::vector<Structure> members, EnsembleOptions o, const std::string& dir, std::shared_ptr<ocl::Context> ctx,
            Interrupter* interrupter)
      : interrupter_(interrupter) {
    o.task_source = [this](PairTask& t) { return pop(t); };
    o.owns = nullptr;
    o.journal_file = "";  // rank 0 journals every rank's records
    o.write_outputs = false;
    o.progress = false;
    o.resume = false;
    graph_ = std::make_unique<EnsembleGraph>(std::move(members), std::move(o), dir, std::move(ctx));
    collector_ = std::make_unique<tbb::flow::function_node<PairRecord, tbb::flow::continue_msg>>(
        graph_->graph(), tbb::flow::serial, [this](const PairRecord& r) {
          std::lock_guard<std::mutex> lock(mutex_);
          outbox_.push_back(r);
          return tbb::flow::continue_msg();
        });
    tbb::flow::make_edge(graph_->finished(), *collector_);
  }
  ~LocalRank() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.clear();  // leaving early (an error): finish only the pairs already in flight
    }
    close();
    if (thread_.joinable()) thread_.join();
    tbb::flow::remove_edge(graph_->finished(), *collector_);
  }

  EnsembleGraph& graph() { return *graph_; }
  void start() {
    thread_ = std::thread([this] {
      try {
        summary_ = graph_->run(interrupter_);
      } catch (...) {
        error_ = std::current_exception();
      }
      done_ = true;
    });
  }
  void push(const std::vector<PairTask>& pairs) {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.insert(queue_.end(), pairs.begin(), pairs.end());
    ready_.notify_all();
  }
  void close() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    ready_.notify_all();
  }
  std::size_t waiting() {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }
  std::vector<PairRecord> take_finished() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<PairRecord> out;
    out.swap(outbox_);
    return out;
  }
  bool done() const { return done_.load(); }
  EnsembleSummary join() {
    if (thread_.joinable()) thread_.join();
    if (error_) std::rethrow_exception(error_);
    return summary_;
  }

private:
  // EnsembleOptions::task_source: the next queued pair; waits while the queue is empty and open.
  bool pop(PairTask& t) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (queue_.empty() && !closed_) {
      if (interrupter_ && interrupter_->interrupted()) return false;
      ready_.wait_for(lock, std::chrono::milliseconds(50));
    }
    if (queue_.empty()) return false;
    t = queue_.front();
    queue_.pop_front();
    return true;
  }

  Interrupter* interrupter_;
  std::unique_ptr<EnsembleGraph> graph_;
  std::unique_ptr<tbb::flow::function_node<PairRecord, tbb::flow::continue_msg>> collector_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<PairTask> queue_;
  bool closed_ = false;
  std::vector<PairRecord> outbox_;
  std::atomic<bool> done_{false};
  std::thread thread_;
  EnsembleSummary summary_;
  std::exception_ptr error_;
};

std::string receive_text(int source, int tag, MPI_Status* status = nullptr) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int count = 0;
  MPI_Get_count(&st, MPI_CHAR, &count);
  std::string text(std::size_t(count), '\0');
  MPI_Recv(text.data(), count, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (status) *status = st;
  return text;
}

void send_text(const std::string& text, int dest, int tag) {
  MPI_Send(text.data(), int(text.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

std::string records_text(const std::vector<PairRecord>& records) {
  json a = json::array();
  for (const PairRecord& r : records) a.push_back(to_json(r));
  return a.dump();
}

std::size_t members_prepared(const EnsembleSummary& s) {
  return std::size_t(std::count_if(s.member_computations.begin(), s.member_computations.end(),
                                   [](std::size_t c) { return c > 0; }));
}

// Every rank must have read the same members with the same parameters as rank 0.
void check_same_header(const std::string& header, int rank) {
  unsigned long long length = header.size();
  MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  std::string root(length, '\0');
  if (rank == 0) root = header;
  MPI_Bcast(root.data(), int(length), MPI_CHAR, 0, MPI_COMM_WORLD);
  int differs = root != header ? 1 : 0, any = 0;
  MPI_Allreduce(&differs, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (any)
    throw InputError("mpi", differs ? "rank " + std::to_string(rank) + " read other members or parameters than rank 0"
                                    : std::string("a rank read other members or parameters than rank 0"));
}

// A rank whose launcher (mpirun's daemon, slurmstepd) was killed is re-parented: it stops at
// once rather than compute on (and, on rank 0, write the journal) beside a resumed run.
void stop_if_orphaned(pid_t launcher) {
  if (launcher != 1 && ::getppid() != launcher) {
    std::fprintf(stderr, "surfdiff-mpi: the launcher (pid %d) is gone; stopping\n", int(launcher));
    std::_Exit(137);
  }
}

void sleep_ms(double ms) { std::this_thread::sleep_for(std::chrono::microseconds(long(ms * 1000))); }

// A worker rank: asks rank 0 for tiles while its queue runs low, sends records as they finish.
void run_worker(LocalRank& me, std::size_t low_water, const MpiEnsembleOptions& m, Interrupter* interrupter) {
  bool outstanding = false, closed = false;
  const pid_t launcher = ::getppid();
  me.start();
  while (true) {
    bool idle = true;
    stop_if_orphaned(launcher);
    if (!closed && interrupter && interrupter->interrupted()) closed = true, me.close();
    if (!closed && !outstanding && me.waiting() < low_water) {
      MPI_Send(nullptr, 0, MPI_UNSIGNED_LONG_LONG, 0, kRequest, MPI_COMM_WORLD);
      outstanding = true, idle = false;
    }
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(0, kTile, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      int count = 0;
      MPI_Get_count(&st, MPI_UNSIGNED_LONG_LONG, &count);
      std::vector<unsigned long long> buf(static_cast<std::size_t>(count));
      MPI_Recv(buf.data(), count, MPI_UNSIGNED_LONG_LONG, 0, kTile, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      outstanding = false, idle = false;
      if (count == 0) {
        closed = true, me.close();
      } else if (!closed) {
        std::vector<PairTask> pairs;
        for (std::size_t i = 0; i + 1 < buf.size(); i += 2) pairs.push_back({std::size_t(buf[i]), std::size_t(buf[i + 1])});
        me.push(pairs);
      }
    }
    const bool finished = me.done();  // read before draining: no record can follow it
    const std::vector<PairRecord> records = me.take_finished();
    if (!records.empty()) send_text(records_text(records), 0, kResult), idle = false;
    if (finished && !outstanding) break;
    if (idle) sleep_ms(m.poll_ms);
  }
  const EnsembleSummary s = me.join();
  send_text(json{{"computed", s.computed}, {"member_computations", s.member_computations}}.dump(), 0, kDone);
}

// Rank 0: keeps the journal, deals the tiles of the pairs not yet journaled on request, and
// collects every rank's records (its own flow graph's too, when it computes).
class Root {
public:
  Root(LocalRank& me, const json& header, const EnsembleOptions& o, const std::string& dir,
       const MpiEnsembleOptions& m, std::size_t low_water, Interrupter* interrupter, MpiEnsembleSummary& sum)
      : me_(me),
        m_(m),
        low_water_(low_water),
        interrupter_(interrupter),
        sum_(sum),
        outputs_(open_run_outputs(dir, o.journal_file, o.write_outputs, header, o.resume)),
        plan_(plan_pairs(me.graph().members().size(), o), o.owns, outputs_.journal.get()),
        dealer_(start_tiles(), std::size_t(sum.ranks)) {
    if (o.progress) progress_ = std::make_unique<Progress>(sum_.planned, sum_.resumed);
    computes_ = m.rank0_computes || sum_.ranks == 1;
    if (!computes_) me_.close(), local_closed_ = true;
  }

  // The communication loop, until rank 0's graph and every worker are done; then the counts.
  void run() {
    const pid_t launcher = ::getppid();
    me_.start();
    while (true) {
      stop_if_orphaned(launcher);
      const bool local_finished = me_.done();  // read before draining: no record can follow it
      const bool idle = !step();
      if (local_finished && workers_done_ == sum_.ranks - 1) break;
      if (idle) sleep_ms(m_.poll_ms);
    }
    for (Outgoing& out : sending_) MPI_Wait(&out.request, MPI_STATUS_IGNORE);
    if (progress_) progress_->finish();
    sum_.local = me_.join();
    sum_.members_prepared_per_rank[0] = members_prepared(sum_.local);
    const std::vector<PairRecord>& all = plan_.done();
    sum_.computed = all.size() - sum_.resumed;
    sum_.failed = std::size_t(std::count_if(all.begin(), all.end(), [](const PairRecord& r) { return !r.ok; }));
    sum_.interrupted = interrupted_ || (interrupter_ && interrupter_->interrupted());
  }

  // The matrices and summary.json of every record (the journal's and this run's).
  void write(const json& header, const std::string& dir, const std::string& device) const {
    json extra = {
        {"pairs", {{"resumed", sum_.resumed}, {"computed", sum_.computed}}},
        {"interrupted", sum_.interrupted},
        {"wall_s", sum_.wall_s},
        {"pairs_per_s", sum_.wall_s > 0 ? double(sum_.computed) / sum_.wall_s : 0.0},
        {"device", device},
        {"mpi", {{"ranks", sum_.ranks}, {"tile", m_.tile}, {"tiles", sum_.tiles}, {"rank0_computes", computes_},
                 {"pairs_per_rank", sum_.pairs_per_rank}, {"tiles_per_rank", sum_.tiles_per_rank},
                 {"members_prepared_per_rank", sum_.members_prepared_per_rank}}},
    };
    write_ensemble_outputs(dir, header, plan_.done(), extra);
  }

private:
  struct Outgoing {
    std::vector<unsigned long long> pairs;
    MPI_Request request;
  };

  // The tiles of the pending pairs; the plan's counts into the summary.
  std::vector<Tile> start_tiles() {
    std::vector<Tile> tiles = make_tiles(plan_.pending(), me_.graph().members().size(), m_.tile);
    sum_.planned = plan_.owned().size();
    sum_.resumed = plan_.resumed();
    sum_.tiles = tiles.size();
    sum_.pairs_per_rank.assign(std::size_t(sum_.ranks), 0);
    sum_.tiles_per_rank.assign(std::size_t(sum_.ranks), 0);
    sum_.members_prepared_per_rank.assign(std::size_t(sum_.ranks), 0);
    return tiles;
  }

  // One pass of the loop: rank 0's own queue topped up, its records and every message taken,
  // finished sends let go. False when nothing happened.
  bool step() {
    bool busy = false;
    if (!interrupted_ && interrupter_ && interrupter_->interrupted()) {
      interrupted_ = true;
      if (!local_closed_) me_.close(), local_closed_ = true;
    }
    if (!local_closed_ && me_.waiting() < low_water_) {
      Tile t;
      if (dealer_.next(0, t)) me_.push(t.pairs), ++sum_.tiles_per_rank[0];
      else me_.close(), local_closed_ = true;
      busy = true;
    }
    for (const PairRecord& r : me_.take_finished()) accept(r, 0), busy = true;
    int flag = 0;
    MPI_Status st;
    while (MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), flag) receive(st), busy = true;
    for (auto it = sending_.begin(); it != sending_.end();) {
      int complete = 0;
      MPI_Test(&it->request, &complete, MPI_STATUS_IGNORE);
      it = complete ? sending_.erase(it) : std::next(it);
    }
    return busy;
  }

  // One message from a worker: a request for a tile, records, or its end.
  void receive(const MPI_Status& st) {
    const int from = st.MPI_SOURCE;
    if (st.MPI_TAG == kRequest) {
      MPI_Recv(nullptr, 0, MPI_UNSIGNED_LONG_LONG, from, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      send_tile(from);
    } else if (st.MPI_TAG == kResult) {
      for (const json& j : json::parse(receive_text(from, kResult))) accept(pair_record_from_json(j), from);
    } else if (st.MPI_TAG == kDone) {
      const json s = json::parse(receive_text(from, kDone));
      std::size_t prepared = 0;
      for (const json& c : s.at("member_computations")) prepared += c.get<std::size_t>() > 0;
      sum_.members_prepared_per_rank[std::size_t(from)] = prepared;
      ++workers_done_;
    } else {
      throw std::logic_error("mpi: unexpected message tag " + std::to_string(st.MPI_TAG) + " from rank " +
                             std::to_string(from));
    }
  }

  // The next tile for worker `to`, or an empty one (no tile left, or interrupted), sent without
  // waiting: rank 0 never blocks in a send.
  void send_tile(int to) {
    Tile t;
    Outgoing& out = sending_.emplace_back();
    if (!interrupted_ && dealer_.next(std::size_t(to), t)) {
      for (const PairTask& p : t.pairs) out.pairs.push_back(p.source), out.pairs.push_back(p.target);
      ++sum_.tiles_per_rank[std::size_t(to)];
    }
    MPI_Isend(out.pairs.data(), int(out.pairs.size()), MPI_UNSIGNED_LONG_LONG, to, kTile, MPI_COMM_WORLD,
              &out.request);
  }

  void accept(const PairRecord& r, int from) {
    if (!plan_.add(r)) return;  // cannot happen: a tile goes to one rank
    if (outputs_.journal) outputs_.journal->append(r);
    ++sum_.pairs_per_rank[std::size_t(from)];
    sum_.failed += !r.ok;
    if (progress_) progress_->update(plan_.done().size() - sum_.resumed, sum_.failed);
  }

  LocalRank& me_;
  const MpiEnsembleOptions& m_;
  std::size_t low_water_;
  Interrupter* interrupter_;
  MpiEnsembleSummary& sum_;
  RunOutputs outputs_;  // the journal and the locks (one writer per directory)
  PairPlan plan_;
  TileDealer dealer_;
  std::unique_ptr<Progress> progress_;
  std::list<Outgoing> sending_;  // tiles on their way
  bool computes_ = true, local_closed_ = false, interrupted_ = false;
  int workers_done_ = 0;
};

}  // namespace

MpiEnsembleSummary run_mpi_ensemble(std::vector<Structure> members, EnsembleOptions o, const std::string& dir,
                                    std::shared_ptr<ocl::Context> ctx, const MpiEnsembleOptions& m,
                                    Interrupter* interrupter) {
  const auto t0 = std::chrono::steady_clock::now();
  MpiEnsembleSummary sum;
  MPI_Comm_rank(MPI_COMM_WORLD, &sum.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &sum.ranks);
  if (m.tile < 1) throw InputError("--tile", "the tile size must be at least 1 member");
  const std::size_t threads = o.threads > 0 ? std::size_t(o.threads) : std::max(1u, std::thread::hardware_concurrency());
  const std::size_t low_water = m.low_water ? m.low_water : 2 * threads + 2;

  LocalRank me(std::move(members), o, dir, ctx, interrupter);
  const json header = me.graph().journal_header();
  check_same_header(header.dump(), sum.rank);
  if (sum.rank != 0) {
    run_worker(me, low_water, m, interrupter);
    sum.local = me.join();
    return sum;
  }
  Root root(me, header, o, dir, m, low_water, interrupter, sum);
  root.run();
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.write_outputs) root.write(header, dir, ctx ? ctx->device().name : std::string("serial"));
  return sum;
}

}  // namespace surfdiff
