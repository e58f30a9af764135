// Gaussian ("meta ball") density of a molecule on a lattice (SPEC.md §3), kept dense; its
// sparse OpenVDB grid is made on request (sparse_density).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CL/cl.h>

#include "nodes/lattice.hpp"
#include "nodes/structure.hpp"

namespace surfdiff {
namespace ocl {
class Context;
}

struct DensityOptions {
  float spacing = 2.0f;          // Δ, Å (original default; the paper's Table 1 sizes are at ≈1 Å)
  float iso = 0.5f;              // the surface is ρ = iso (ρ has peak 1 per atom)
  float radius_scale = 1.0f;     // σ_i = radius_scale · r_i
  float cutoff_sigma = 4.0f;     // contributions beyond cutoff_sigma · σ_i are dropped
  float padding_voxels = 10.0f;  // box = atoms ± (max r_i · radius_scale + padding_voxels · Δ)
  bool include_hydrogens = false;  // hydrogens widen the surface; off so that files with and
                                   // without H (crystal vs MD) give comparable surfaces
  std::size_t max_voxels = 200'000'000;  // refuse larger lattices before allocating

  // Throws InputError("--spacing", ...) etc. for values out of range.
  void validate() const;
};

// An atom as the density sees it: centre and σ.
struct DensityAtom {
  Vec3 position;
  float sigma;
};

// The atoms of a structure that make its surface under these options, with σ_i.
// Throws InputError(structure.path, ...) when none remain.
std::vector<DensityAtom> density_atoms(const Structure& s, const DensityOptions& o);

// The lattice a molecule's density lives on: its atoms' box padded as in DensityOptions,
// aligned to spacing·ℤ³. Throws InputError("--spacing", ...) when it exceeds max_voxels.
Lattice density_lattice(const std::vector<DensityAtom>& atoms, const DensityOptions& o);
// The smallest aligned lattice holding both (for a pair after alignment).
Lattice union_lattice(const Lattice& a, const Lattice& b);

struct VdbDensity;  // the OpenVDB FloatGrid (see nodes/vdb_density.hpp)

struct Density {
  ScalarField field;  // the values the kernels, the extraction and the pairs read
};

// The density as a sparse openvdb::FloatGrid (named "density", zero beyond every cut-off the
// background), made from the dense values when asked for: `surface --vdb` writes one, while a
// member held for an ensemble's pairs does not carry it (about 1 MB of a 7 MB member at 1 Å).
struct SparseDensity {
  std::shared_ptr<const VdbDensity> grid;
  std::size_t active_voxels = 0;  // voxels the grid stores (ρ > 0 within cut-off)
};
SparseDensity sparse_density(const Density& d);

// ρ(x) = Σ exp(−|x − x_i|² / (2σ_i²)) at every node of `lattice`. With ctx the sum runs as an
// OpenCL kernel, without it in plain serial C++ (the reference).
Density gaussian_density(const std::vector<DensityAtom>& atoms, const Lattice& lattice,
                         const DensityOptions& o, const ocl::Context* ctx);

// gaussian_density on ctx's device, enqueued and flushed, not waited for: for a device stage
// that returns at once (graph/). Once done has completed, finish_gaussian_density gives the
// Density gaussian_density returns, bit for bit. ctx must outlive done.
struct DensityPending {
  DensityPending();
  ~DensityPending();
  Density density;  // lattice set; values filled when done completes
  cl_event done = nullptr;
  struct Commands;  // the device buffers
  std::unique_ptr<Commands> commands;
};
// Throws InputError as gaussian_density does (before anything is enqueued).
std::unique_ptr<DensityPending> enqueue_gaussian_density(const std::vector<DensityAtom>& atoms,
                                                         const Lattice& lattice, const DensityOptions& o,
                                                         const ocl::Context& ctx);
Density finish_gaussian_density(DensityPending& pending);

// Writes the OpenVDB grid to a .vdb file.
void write_vdb(const SparseDensity& d, const std::string& path);

}  // namespace surfdiff
