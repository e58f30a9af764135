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
