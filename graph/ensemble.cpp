#include "graph/ensemble.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <tuple>

#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include "graph/matrix_output.hpp"
#include "graph/member_chain.hpp"
#include "graph/pair_output.hpp"
#include "graph/progress.hpp"
#include "graph/residue_output.hpp"
#include "graph/summary_file.hpp"
#include "nodes/atomic_file.hpp"
#include "nodes/error.hpp"
#include "nodes/mesh.hpp"

namespace surfdiff {

using nlohmann::json;

std::vector<PairTask> plan_pairs(std::size_t n, const EnsembleOptions& o) {
  std::vector<PairTask> out;
  if (o.pairs == PairSelection::Against) {
    if (o.against >= n) throw InputError("--pairs", "against: no member " + std::to_string(o.against));
    for (std::size_t s = 0; s < n; ++s)
      if (s != o.against) out.push_back({s, o.against});
    return out;
  }
  const std::size_t b = std::max<std::size_t>(1, o.tile);
  for (std::size_t bs = 0; bs < n; bs += b)
    for (std::size_t bt = 0; bt < n; bt += b)
      for (std::size_t s = bs; s < std::min(n, bs + b); ++s)
        for (std::size_t t = bt; t < std::min(n, bt + b); ++t)
          if (o.pairs == PairSelection::All || s < t) out.push_back({s, t});
  return out;
}

std::vector<PairTask> issue_order(std::vector<PairTask> pairs, std::size_t sources, std::size_t tile) {
  sources = std::max<std::size_t>(1, sources), tile = std::max<std::size_t>(1, tile);
  auto key = [&](const PairTask& p) { return std::make_tuple(p.source / sources, p.target / tile, p.source, p.target); };
  std::stable_sort(pairs.begin(), pairs.end(), [&](const PairTask& a, const PairTask& b) { return key(a) < key(b); });
  return pairs;
}

double estimate_member_mb(const Structure& s, const DensityOptions& o) {
  Vec3 lo(1e30f, 1e30f, 1e30f), hi(-1e30f, -1e30f, -1e30f);
  for (const Atom& a : s.atoms) lo = min(lo, a.position), hi = max(hi, a.position);
  const float pad = 2 * (2.0f + o.padding_voxels * o.spacing);
  const double voxels = double((hi.x - lo.x + pad) / o.spacing) * ((hi.y - lo.y + pad) / o.spacing) *
                        ((hi.z - lo.z + pad) / o.spacing);
  // dense ρ (4 B) and the active mask (1 B) per voxel, 2 B per voxel for the heap around them,
  // 8 MB for the mesh and the atoms. An XTC frame of 1m40 at 1 Å (372k voxels, 38.7k vertices,
  // 4061 atoms) allocates 6.0 MB and adds about 11 MB to the RSS of a run that caches it.
  return voxels * (4 + 1 + 2) / 1e6 + 8.0;
}

double estimate_pair_mb(const Structure& s, const DensityOptions& o) {
  // Pair lattice ≈ 1.3 member lattices: two densities, packed (ρ,∇ρ) copies for the kernels,
  // the GVF field (float4 × 2 buffers), active masks.
  return 1.3 * (estimate_member_mb(s, o) - 8.0) / 7.0 * (4 + 4 + 16 + 16 + 32 + 2) + 20.0;
}

double peak_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0;
}

// Half of the budget (beyond the program's base) goes to the member cache, the rest to the pairs
// in flight, of which threads + 1 keep every stage busy. Caching every member instead costs RSS
// that the heap does not give back: the 101-frame XTC matrix with all 101 cached peaked at
// 1406 and 1505 MB against 1324 and 1344 MB with the 88 of this rule, for 1-5 % of wall time
// (docs/performance.md). When even two members and one pair do not fit, those are kept and
// the budget is exceeded (a run cannot do with less).
MemoryPlan plan_memory(const std::vector<Structure>& members, const EnsembleOptions& o, std::size_t threads) {
  double member_mb = 0, pair_mb = 0;
  for (const Structure& s : members) {
    member_mb = std::max(member_mb, estimate_member_mb(s, o.pair.density));
    pair_mb = std::max(pair_mb, estimate_pair_mb(s, o.pair.density));
  }
  const double base = 150.0;  // the program, OpenCL runtime, kernels
  const double room = o.memory_budget_mb - base;
  MemoryPlan b;
  b.cache = o.member_cache ? o.member_cache : std::size_t(std::max(2.0, std::floor(0.5 * room / member_mb)));
  b.cache = std::min(b.cache, members.size());
  const double left = room - double(b.cache) * member_mb;
  b.in_flight = o.max_in_flight ? o.max_in_flight
                                : std::min(threads + 1, std::size_t(std::max(1.0, std::floor(left / pair_mb))));
  return b;
}

namespace {

std::size_t thread_count(int requested) {
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  return requested > 0 ? std::size_t(requested) : hw;
}

json make_journal_header(const std::vector<Structure>& members, const EnsembleOptions& o) {
  json m = json::array();
  for (const Structure& s : members) m.push_back({{"label", s.label}, {"path", s.path}, {"model", s.model}});
  json p = pair_options_json(o.pair);
  p["pairs"] = o.pairs == PairSelection::All ? "all" : (o.pairs == PairSelection::Upper ? "upper" : "against");
  if (o.pairs == PairSelection::Against) p["against"] = o.against;
  p["custom_attribute"] = bool(o.attribute);
  return {{"surfdiff_journal", 1}, {"members", m}, {"parameters", p}};
}

// A member against itself (--pairs all): every vertex maps onto itself, nothing is unmapped, the
// potentials are equal, so every difference is 0 and every similarity 1 (D_*, SI and ED stay NaN
// without an attribute, as for any pair). Computed, the same pair gives float noise (D_phi about
// 1e-5; test_pair bounds it).
PairRecord self_pair_record(std::size_t member, const MemberProducts& m) {
  GlobalDescriptors g;  // differences 0
  g.has_attribute = m.potential != nullptr;
  g.RMSD = 0;
  g.mapped_area = g.total_area = surface_area(m.surface.mesh);
  g.triangles = m.surface.mesh.triangles.size();
  if (g.has_attribute) g.SI = g.SI_pipsa = 1, g.ED = g.ED_pipsa = 0;
  PairRecord rec;
  rec.source = rec.target = member;
  rec.set_descriptors(g);
  rec.vertices = m.surface.mesh.positions.size();
  rec.ok = true;
  return rec;
}

// Residue descriptors are computed only where they are written (pair outputs, against=M
// tables): decided once here, not by copying the options for every pair.
EnsembleOptions with_residues_where_written(EnsembleOptions o) {
  o.pair.residues = o.save_pairs || o.pairs == PairSelection::Against;
  return o;
}

}  // namespace

EnsembleGraph::EnsembleGraph(std::vector<Structure> members, EnsembleOptions o, std::string out_dir,
                             std::shared_ptr<ocl::Context> ctx)
    : EnsembleGraph(std::move(members), std::move(o), std::move(out_dir),
                    std::vector<std::shared_ptr<ocl::Context>>{std::move(ctx)}) {}

EnsembleGraph::EnsembleGraph(std::vector<Structure> members, EnsembleOptions o, std::string out_dir,
                             std::vector<std::shared_ptr<ocl::Context>> devices)
    : members_(std::move(members)),
      options_(with_residues_where_written(std::move(o))),
      dir_(std::move(out_dir)),
      pools_(device_pools(std::move(devices))),
      pool_(*pools_.front()),
      threads_(thread_count(options_.threads)),
      memory_(plan_memory(members_, options_, threads_)),
      cache_(members_.size(), member_recipe(), memory_.cache),
      max_in_flight_(memory_.in_flight),
      pairs_(graph_, [this](tbb::flow_control& fc) { return next_pair(fc); }),
      limiter_(graph_, max_in_flight_),
      admit_(graph_, tbb::flow::unlimited, [this](const PairTask& t) { return admit(t); }),
      member_stages_(graph_, cache_, pool_),
      self_pairs_(graph_, tbb::flow::unlimited,
                  [](const PairFlow& p, SelfPairs::output_ports_type& ports) {
                    if (p.ok() && p.task.source == p.task.target) std::get<1>(ports).try_put(p);
                    else std::get<0>(ports).try_put(p);
                  }),
      pair_stages_(graph_, options_.pair, pool_pointers(pools_)),
      record_(graph_, tbb::flow::unlimited, [this](const PairFlow& p) { return record(p); }),
      journal_node_(graph_, tbb::flow::serial, [this](const PairRecord& r) { return to_journal(r); }),
      finished_(graph_),
      release_(graph_, tbb::flow::unlimited, [](const PairRecord&) { return tbb::flow::continue_msg(); }) {
  if (members_.empty()) throw InputError("ensemble", "no members");
  std::set<std::string> seen;
  for (const Structure& s : members_)
    if (!seen.insert(s.label).second) throw InputError(s.path, "member label '" + s.label + "' is not unique");
  connect();
}

void EnsembleGraph::connect() {
  tbb::flow::make_edge(pairs_, limiter_);
  tbb::flow::make_edge(limiter_, admit_);
  tbb::flow::make_edge(admit_, member_stages_.input());
  tbb::flow::make_edge(member_stages_.output(), self_pairs_);
  tbb::flow::make_edge(tbb::flow::output_port<0>(self_pairs_), pair_stages_.input());
  tbb::flow::make_edge(tbb::flow::output_port<1>(self_pairs_), record_);
  tbb::flow::make_edge(pair_stages_.output(), record_);
  tbb::flow::make_edge(record_, journal_node_);
  tbb::flow::make_edge(journal_node_, finished_);
  tbb::flow::make_edge(finished_, release_);
  tbb::flow::make_edge(release_, limiter_.decrementer());
}

// The members as read, the run's options, and after each member: pdb2pqr's report, the
// caller's attribute.
MemberRecipe EnsembleGraph::member_recipe() {
  MemberRecipe r;
  r.structure = [this](std::size_t i) -> const Structure& { return members_.at(i); };
  r.options = std::make_shared<const PairOptions>(options_.pair);
  r.finish = [this](std::size_t i, MemberProducts& m) {
    if (m.from_pdb2pqr) report_pdb2pqr(i, m);
    if (options_.attribute) {
      m.potential = options_.attribute(members_[i]);
      attach_pipsa_skin(m, options_.pair);
    }
  };
  return r;
}

// The input node's body: the next pending pair of the plan, or of task_source when set (skipping
// pairs the journal has); stops at the end or once interrupted.
PairTask EnsembleGraph::next_pair(tbb::flow_control& fc) {
  if (interrupter_ && interrupter_->interrupted()) {
    fc.stop();
    return {};
  }
  if (options_.task_source) {
    PairTask t;
    while (options_.task_source(t))
      if (!plan_.is_done(t)) return t;
    fc.stop();
    return {};
  }
  if (next_ >= issue_.size()) {
    fc.stop();
    return {};
  }
  return issue_[next_++];
}

// The journal node's body (serial): the record appended to the journal and to this run's.
PairRecord EnsembleGraph::to_journal(const PairRecord& r) {
  if (journal_) journal_->append(r);
  records_.push_back(r);
  if (on_progress_) on_progress_(records_.size(), 0);
  return r;
}

EnsembleGraph::~EnsembleGraph() = default;

nlohmann::json EnsembleGraph::journal_header() const { return surfdiff::make_journal_header(members_, options_); }

namespace {

// One DOT node per stage: its name, what it does, its concurrency and where it runs.
void dot_stage(std::ostringstream& d, const StageInfo& s, const std::string& concurrency,
               const std::string& device) {
  const bool on_device = s.place == StagePlace::Device;
  d << "  " << s.name << " [shape=box" << (on_device ? ", style=filled, fillcolor=lightblue" : "")
    << ", label=\"" << s.name << "\\n" << s.does << "\\nconcurrency " << concurrency << "\\n"
    << (on_device ? "device: " + device : std::string("host")) << "\"];\n";
}

}  // namespace

std::string EnsembleGraph::dot() const {
  std::ostringstream d;
  const std::string device = pool_.base().device().name;
  const std::string bounded = "unlimited (at most " + std::to_string(max_in_flight_) + " pairs in flight, " +
                              std::to_string(threads_) + " threads)";
  d << "digraph ensemble {\n  rankdir=LR;\n"
    << "  pairs [label=\"pairs (input_node)\\n" << members_.size() << " members\\nhost\"];\n"
    << "  limiter [label=\"limiter\\n" << max_in_flight_ << " in flight\\nhost\"];\n"
    << "  admit [label=\"admit\\nconcurrency unlimited\\nhost\"];\n";
  const auto& member = MemberStageNodes::stages();
  dot_stage(d, member[0], "serial", device);
  for (std::size_t k = 1; k < member.size(); ++k) dot_stage(d, member[k], "unlimited", device);
  for (const StageInfo& s : PairStageNodes::stages()) dot_stage(d, s, bounded, device);
  d << "  record [label=\"record\\nconcurrency unlimited\\nhost\"];\n"
    << "  journal [label=\"journal (serial)\\nhost\"];\n  finished [label=\"finished (broadcast)\"];\n"
    << "  release [label=\"release\"];\n"
    << "  pairs -> limiter -> admit -> member_cache;\n"
    << "  member_cache -> member_input [label=\"member request\"];\n  member_input";
  for (std::size_t k = 2; k < member.size(); ++k) d << " -> " << member[k].name;
  d << ";\n  member_finish -> member_cache [label=\"member products\"];\n"
    << "  self_pairs [label=\"self_pairs\\nS = T: no stages (all differences 0)\\nhost\"];\n"
    << "  self_pairs -> record [label=\"S = T\"];\n  member_cache -> self_pairs";
  for (const StageInfo& s : PairStageNodes::stages()) d << " -> " << s.name;
  d << " -> record -> journal -> finished -> release;\n"
    << "  release -> limiter [style=dashed, label=\"decrement\"];\n}\n";
  return d.str();
}

void EnsembleGraph::report_pdb2pqr(std::size_t member, const MemberProducts& m) {
  if (options_.progress) std::fprintf(stderr, "\n%s: %s\n", m.structure.label.c_str(), summary(m.pdb2pqr).c_str());
  if (journal_) journal_->append_member(member, {{"label", m.structure.label}, {"pdb2pqr", pdb2pqr_json(m.pdb2pqr)}});
}

// Every device builds (or loads) its programs before the first pair, so that no pair's phases
// pay for it. On the calling thread, one device after another: a program built from source
// runs clang, whose LLVM gives the building thread a signal stack of its own, and a thread made
// here to exit afterwards is not where that should happen (ASan cannot unmap such a stack).
void EnsembleGraph::warm_devices() {
  for (const auto& pool : pools_) {
    try {
      pool->base().warm_programs();
    } catch (...) {
      // Not here: the device's stages meet the same error and its pairs fail with the build log.
    }
  }
}

PairFlow EnsembleGraph::admit(const PairTask& t) {
  const std::size_t now = ++in_flight_;
  std::size_t peak = peak_in_flight_.load();
  while (now > peak && !peak_in_flight_.compare_exchange_weak(peak, now)) {}
  PairFlow p;
  p.task = t;
  return p;
}

PairRecord EnsembleGraph::record(const PairFlow& p) {
  PairRecord rec;
  rec.source = p.task.source, rec.target = p.task.target;
  rec.device = p.device;
  rec.device_errors = p.device_errors;
  try {
    if (!p.ok()) throw std::runtime_error(p.error);
    if (p.task.source == p.task.target) {  // 0 by definition, not computed (self_pair_record says why)
      rec = self_pair_record(p.task.source, *p.source);
      --in_flight_;
      return rec;
    }
    const PairResult& r = *p.result;
    if (const std::string w = potential_warning(r); !w.empty() && options_.progress)
      std::fprintf(stderr, "\n%s\n", w.c_str());
    rec.set_descriptors(r.global);
    rec.t_sum = r.times.sum();
    rec.vertices = r.mapped.positions.size();
    rec.ok = true;
    if (options_.pairs == PairSelection::Against) write_member_residues(dir_, p.task.source, r);
    if (options_.save_pairs)
      write_pair_outputs(dir_ + "/pairs/" + std::to_string(p.task.source) + "_" + std::to_string(p.task.target), r,
                         options_.pair, pool_.base().device().name);
  } catch (const std::exception& e) {
    rec.ok = false;
    rec.error = e.what();
  }
  --in_flight_;
  return rec;
}

EnsembleSummary EnsembleGraph::run(Interrupter* interrupter) {
  const auto t0 = std::chrono::steady_clock::now();
  RunOutputs outputs = open_run_outputs(dir_, options_.journal_file, options_.write_outputs, journal_header(),
                                        options_.resume);
  journal_ = std::move(outputs.journal);
  interrupter_ = interrupter;
  plan_ = PairPlan(plan_pairs(members_.size(), options_), options_.owns, journal_.get());
  // Source blocks as large as the cache holds beside a tile of targets and the pairs in flight.
  const std::size_t tile = std::max<std::size_t>(1, options_.tile), room = cache_.capacity();
  issue_ = issue_order(plan_.pending(), room > 2 * tile + max_in_flight_ ? room - tile - max_in_flight_ : tile, tile);
  next_ = 0;
  records_.clear();

  EnsembleSummary sum;
  sum.planned = plan_.owned().size();
  sum.resumed = plan_.resumed();
  sum.threads = int(threads_);
  sum.max_in_flight = max_in_flight_;
  run_graph(sum);
  all_records_ = plan_.done();
  all_records_.insert(all_records_.end(), records_.begin(), records_.end());
  count_run(sum, t0);
  if (options_.write_outputs) write_outputs(sum);
  return sum;
}

// Runs the graph over the pending pairs (progress on stderr, a trace when asked for).
void EnsembleGraph::run_graph(EnsembleSummary& sum) {
  std::unique_ptr<Progress> progress;
  if (options_.progress) progress = std::make_unique<Progress>(sum.planned, sum.resumed);
  std::size_t failed = 0;
  std::vector<std::size_t> on_device(pools_.size(), 0);
  on_progress_ = [&](std::size_t n, std::size_t) {
    const PairRecord& r = records_.back();
    if (!r.ok) ++failed;
    if (r.ok && r.device >= 0 && std::size_t(r.device) < on_device.size()) ++on_device[std::size_t(r.device)];
    if (progress && on_device.size() > 1) {  // "devices 12+8": the pairs each device computed
      std::string note = "devices ";
      for (std::size_t d = 0; d < on_device.size(); ++d) note += (d ? "+" : "") + std::to_string(on_device[d]);
      progress->set_note(note);
    }
    if (progress) progress->update(n, failed);
  };
  warm_devices();
  std::unique_ptr<Trace> trace;
  if (!options_.trace_file.empty()) trace = std::make_unique<Trace>();
  member_stages_.set_trace(trace.get());
  pair_stages_.set_trace(trace.get());
  {
    // Process-wide: threads_ TBB workers and the thread that waits here run the node bodies.
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads_ + 1);
    pairs_.activate();
    graph_.wait_for_all();
  }
  member_stages_.set_trace(nullptr);
  pair_stages_.set_trace(nullptr);
  if (trace) {
    const double wall_us = trace->now_us();
    for (std::size_t d = 0; d < pools_.size(); ++d) sum.device_busy.push_back(trace->busy_fraction(int(d), wall_us));
    write_file_atomically(options_.trace_file, trace->json());
  }
  if (progress) progress->finish();
  on_progress_ = nullptr;
}

// The counts and measures of the run that just ended (all_records_ set).
void EnsembleGraph::count_run(EnsembleSummary& sum, std::chrono::steady_clock::time_point t0) {
  sum.computed = records_.size();
  for (const PairRecord& r : all_records_) sum.failed += !r.ok;
  sum.interrupted = interrupter_ && interrupter_->interrupted();
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sum.pairs_per_s = sum.wall_s > 0 ? double(sum.computed) / sum.wall_s : 0;
  sum.peak_rss_mb = peak_rss_mb();
  sum.peak_in_flight = peak_in_flight_.load();
  for (std::size_t i = 0; i < members_.size(); ++i) sum.member_computations.push_back(cache_.computations(i));
  sum.device_pairs.assign(pools_.size(), 0);
  for (std::size_t d = 0; d < pools_.size(); ++d) sum.device_retired.push_back(pair_stages_.device_health(d).retired);
  for (const PairRecord& r : records_)
    if (r.ok && r.device >= 0 && std::size_t(r.device) < pools_.size()) ++sum.device_pairs[std::size_t(r.device)];
}

// The matrices, the residue tables (against=M) and summary.json of all_records_.
void EnsembleGraph::write_outputs(const EnsembleSummary& sum) const {
  SummaryContent c;
  for (const Structure& s : members_) c.members.push_back(s.label), c.paths.push_back(s.path);
  write_matrices(dir_, c.members, all_records_);
  if (options_.pairs == PairSelection::Against) write_residue_tables(dir_, c.members);
  c.pairs = {{"planned", sum.planned}, {"resumed", sum.resumed}, {"computed", sum.computed},
             {"complete", !sum.interrupted && all_records_.size() >= sum.planned}};
  c.parameters = journal_header()["parameters"];
  c.extra = {
      {"interrupted", sum.interrupted},
      {"wall_s", sum.wall_s},
      {"pairs_per_s", sum.pairs_per_s},
      {"peak_rss_mb", sum.peak_rss_mb},
      {"memory_budget_mb", options_.memory_budget_mb},
      {"threads", sum.threads},
      {"max_in_flight", sum.max_in_flight},
      {"peak_in_flight", sum.peak_in_flight},
      {"member_cache", cache_.resident()},
      {"member_computations", sum.member_computations},
      {"device", pool_.base().device().name},
      {"devices", json::array()},
  };
  for (std::size_t d = 0; d < pools_.size(); ++d) {
    const ocl::DeviceInfo& info = pools_[d]->base().device();
    c.extra["devices"].push_back({{"index", info.index}, {"name", info.name}, {"pairs", sum.device_pairs[d]}});
    if (d < sum.device_busy.size()) c.extra["devices"].back()["busy_fraction"] = sum.device_busy[d];
    const DeviceHealth h = pair_stages_.device_health(d);
    c.extra["devices"].back()["failed_pairs"] = h.failures;
    c.extra["devices"].back()["retired"] = h.retired;
    if (!h.last_error.empty()) c.extra["devices"].back()["last_error"] = h.last_error;
  }
  write_summary(dir_, c, all_records_);
}

}  // namespace surfdiff
