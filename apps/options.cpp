#include "apps/options.hpp"

#include <chrono>
#include <mutex>

#include <CLI/CLI.hpp>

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
  cmd.add_option("--device", o.device, "OpenCL device: auto, cpu, gpu or a number from 'surfdiff devices'")->capture_default_str();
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
  cmd.add_option("--apbs-cache", p.potential.apbs.cache_dir, "Cache directory for APBS maps");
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

}  // namespace surfdiff::app
