#include "apps/options.hpp"

#include <chrono>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "graph/ensemble_inputs.hpp"
#include "nodes/error.hpp"
#include "opencl/context.hpp"

namespace surfdiff::app {

void add_surface_options(CLI::App& cmd, SurfaceOptions& o) {
  cmd.add_option("--spacing", o.density.spacing, "Lattice spacing Δ in Å")->capture_default_str();
  cmd.add_option("--iso", o.density.iso, "Iso-value of the Gaussian density (peak 1 per atom)")->capture_default_str();
  cmd.add_option("--radius-scale", o.density.radius_scale, "σ_i = radius-scale · r_i")->capture_default_str();
  cmd.add_option("--cutoff", o.density.cutoff_sigma, "Gaussian cut-off in σ")->capture_default_str();
  cmd.add_option("--padding", o.density.padding_voxels, "Lattice padding beyond the atoms, in voxels")->capture_default_str();
  cmd.add_option("--max-voxels", o.density.max_voxels, "Refuse lattices larger than this")->capture_default_str();
  cmd.add_option("--regularize", o.regularisation.iterations, "Regularisation iterations (0 = off)")->capture_default_str();
  cmd.add_flag("--hydrogens", o.density.include_hydrogens, "Let hydrogens contribute to the surface");
  cmd.add_flag("--keep-waters", o.structure.keep_waters, "Keep water molecules");
  cmd.add_flag("!--no-hetero", o.structure.keep_hetero, "Drop HETATM records (ligands)");
  cmd.add_option("--chains", o.structure.chains, "Comma-separated chain ids to keep (default: all)");
  cmd.add_option("--device", o.device, "OpenCL device: auto, cpu, gpu or a number from 'surfdiff devices' (ensemble: also all, or a list such as 0,2)")->capture_default_str();
}

void add_pair_options(CLI::App& cmd, PairCommandOptions& a) {
  cmd.add_option("--potential", a.potential, "auto | none | coulomb | apbs | dx:S.dx,T.dx")->capture_default_str();
  cmd.add_option("--align-atoms", a.align_atoms, "backbone | ca | heavy")->capture_default_str();
  PairOptions& p = a.pair;
  cmd.add_flag("!--no-align", p.align, "Skip the rigid alignment (frames already superposed)");
  cmd.add_option("--gvf-iterations", p.gvf.iterations, "GVF iterations (Eq. 5)")->capture_default_str();
  cmd.add_option("--gvf-dt", p.gvf.dt, "GVF time step, lattice units (≤ 1/6)")->capture_default_str();
  cmd.add_option("--gvf-tolerance", p.gvf.tolerance, "Stop the GVF when the max change falls below this")->capture_default_str();
  cmd.add_option("--map-step", p.mapping.initial_step, "Initial mapping step, × spacing")->capture_default_str();
  cmd.add_option("--map-freeze-step", p.mapping.freeze_step, "A vertex freezes below this step, × spacing")->capture_default_str();
  cmd.add_option("--map-iterations", p.mapping.max_iterations, "Mapping steps at most")->capture_default_str();
  cmd.add_option("--refine-levels", p.refinement.max_level, "Refinement rounds (0 = off)")->capture_default_str();
  cmd.add_option("--refine-edge", p.refinement.max_edge, "Split edges longer than this, × spacing")->capture_default_str();
  cmd.add_option("--unmapped-tolerance", p.unmapped.tolerance,
                 "A mapped vertex within this × spacing of a cell the target surface crosses counts as mapped")
      ->capture_default_str();
  cmd.add_option("--apbs-cache", p.potential.apbs.cache_dir, "Cache directory for APBS maps");
  cmd.add_option("--potential-offset", p.potential.offset,
                 "Sample the potential this far (Å) outside the surface, along its normal")
      ->capture_default_str();
  cmd.add_option("--phi-bound", p.potential.outlier_bound,
                 "Warn when a vertex samples |φ| above this (kT/e): a sample next to a charge")
      ->capture_default_str();
  add_surface_options(cmd, a.surface);
}

PairOptions PairCommandOptions::resolve() const {
  PairOptions o = pair;
  o.structure = surface.structure;
  o.density = surface.density;
  o.regularisation = surface.regularisation;
  o.alignment.atoms = parse_alignment_atoms(align_atoms);
  const PotentialOptions parsed = parse_potential(potential);
  o.potential.kind = parsed.kind;
  o.potential.dx_source = parsed.dx_source;
  o.potential.dx_target = parsed.dx_target;
  o.validate();
  return o;
}

namespace {

void parse_pairs(const std::string& text, const std::vector<Structure>& members, EnsembleOptions& o) {
  if (text == "all") { o.pairs = PairSelection::All; return; }
  if (text == "upper") { o.pairs = PairSelection::Upper; return; }
  if (text.rfind("against=", 0) == 0) {
    const std::string who = text.substr(8);
    o.pairs = PairSelection::Against;
    for (std::size_t i = 0; i < members.size(); ++i)
      if (members[i].label == who || members[i].path == who) { o.against = i; return; }
    char* end = nullptr;
    const long n = std::strtol(who.c_str(), &end, 10);
    if (!who.empty() && *end == '\0' && n >= 0 && std::size_t(n) < members.size()) { o.against = std::size_t(n); return; }
    throw InputError("--pairs", "against=" + who + ": no member has that label, path or index");
  }
  throw InputError("--pairs", "expected all, upper or against=MEMBER (got '" + text + "')");
}

}  // namespace

std::vector<Structure> EnsembleCommandOptions::resolve(EnsembleOptions& o) const {
  if (threads < 0) throw InputError("--threads", "must be >= 0");
  if (!(memory_mb > 0)) throw InputError("--memory-budget", "must be > 0 MB");
  EnsembleInputOptions in;
  in.structure = options.resolve().structure;
  in.topology = topology;
  in.frames = frames;
  std::vector<Structure> members = collect_members(inputs, in);
  configure(members, o);
  return members;
}

void EnsembleCommandOptions::configure(const std::vector<Structure>& members, EnsembleOptions& o) const {
  if (threads < 0) throw InputError("--threads", "must be >= 0");
  if (!(memory_mb > 0)) throw InputError("--memory-budget", "must be > 0 MB");
  o.pair = options.resolve();
  if (members.size() < 2 && pairs != "all") throw InputError("ensemble", "needs at least two members");
  parse_pairs(pairs, members, o);
  o.threads = threads;
  o.max_in_flight = max_in_flight;
  o.member_cache = member_cache;
  o.memory_budget_mb = memory_mb;
  o.resume = resume;
  o.save_pairs = save_pairs;
  o.progress = !quiet;
}

void add_ensemble_options(CLI::App& cmd, EnsembleCommandOptions& a, bool per_rank) {
  const std::string each = per_rank ? " per rank" : "";
  cmd.add_option("inputs", a.inputs,
                 "Structure files, directories, lists (.txt), multi-model files, trajectories (.dcd/.xtc)")->required();
  cmd.add_option("-o,--output", a.output, per_rank ? "Output directory (rank 0 writes it)" : "Output directory")->required();
  cmd.add_option("--pairs", a.pairs, "all | upper | against=MEMBER")->capture_default_str();
  cmd.add_option("--threads", a.threads, "Pair chains at once" + each + " (0 = all cores)")->capture_default_str();
  cmd.add_option("--max-in-flight", a.max_in_flight, "Pairs in flight" + each + " at most (0 = from --memory-budget)");
  cmd.add_option("--member-cache", a.member_cache, "Members kept in memory" + each + " (0 = from --memory-budget)");
  cmd.add_option("--memory-budget", a.memory_mb, "Memory" + each + " for products and pairs in flight, MB")->capture_default_str();
  cmd.add_flag("--resume", a.resume, "Continue from DIR/journal.jsonl (of an MPI or a single-process run)");
  cmd.add_flag("--save-pairs", a.save_pairs, "Also write DIR/pairs/<s>_<t>/ for every pair");
  cmd.add_option("--topology", a.topology, "Topology PDB for trajectory inputs");
  cmd.add_option("--frames", a.frames, "Trajectory frames start:stop:step")->capture_default_str();
  cmd.add_flag("-q,--quiet", a.quiet, "No progress output");
  add_pair_options(cmd, a.options);
}

void create_parent_directory(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) throw InputError("-o", "cannot create " + parent.string() + " (" + ec.message() + ")");
}

std::vector<std::shared_ptr<ocl::Context>> opencl_contexts(const std::string& device) {
  const std::vector<ocl::DeviceInfo> chosen = ocl::choose_devices(device);
  if (chosen.size() == 1) return {opencl_context(std::to_string(chosen.front().index))};
  std::vector<std::shared_ptr<ocl::Context>> out;
  for (const ocl::DeviceInfo& d : chosen) out.push_back(ocl::Context::create(d));
  return out;
}

std::shared_ptr<ocl::Context> opencl_context(const std::string& device) {
  static std::mutex m;
  static std::shared_ptr<ocl::Context> ctx;
  std::lock_guard<std::mutex> lock(m);
  if (!ctx) ctx = ocl::Context::create(device);
  return ctx;
}

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}
double ms_since(double start) { return now_ms() - start; }

std::string out_of_range_message(const std::vector<std::string>& args, const std::exception& e) {
  // The argument whose value std::stoll, the conversion CLI11 uses, refuses as out of range.
  for (const std::string& a : args) {
    const std::size_t eq = a.find('=');
    if (a.size() < 2 || a[0] != '-' || eq == std::string::npos) continue;
    const std::string value = a.substr(eq + 1);
    try {
      (void)std::stoll(value);
    } catch (const std::out_of_range&) {
      return a.substr(0, eq) + ": the value '" + value.substr(0, 24) + (value.size() > 24 ? "..." : "") +
             "' is out of range";
    } catch (const std::invalid_argument&) {
    }
  }
  return std::string("the command line: ") + e.what();
}

}  // namespace surfdiff::app
