// Mesh regularisation by a deformable model that relaxes the mesh on its level set (SPEC.md §5).
#pragma once

#include <vector>

#include "nodes/lattice.hpp"
#include "nodes/mesh.hpp"
#include "nodes/aligned_allocator.hpp"
#include "opencl/regularisation.hpp"

namespace surfdiff {

struct RegularisationOptions {
  int iterations = 10;            // cap (paper: about 10 iterations to converge); 0 = off
  float tension = 0.5f;           // τ, weight of the umbrella Laplacian Δs
  float rigidity = 0.5f;          // ρ, weight of Δ²s
  float force_scale = 1.0f;       // σ
  float external_weight = 0.5f;   // μ: 0 would be pure smoothing (MegaMol's defect), 1 no smoothing
  float initial_step = 0.5f;      // × Δ: the largest external move; halves at each crossing
  float freeze_displacement = 1e-3f;  // × Δ: a vertex that moves less than this stops
  int projection_steps = 16;      // Newton steps onto ρ = iso at the end (0 = none)
  float iso = 0.5f;

  void validate() const;  // InputError("--regularize", ...) for values out of range
};

struct RegularisationReport {
  int iterations = 0;
  std::size_t frozen = 0;           // vertices that stopped before the cap
  float max_distance = 0;           // max first-order distance |ρ − iso| / |∇ρ| after, Å
  float max_distance_before = 0;    // the same before, Å
};

// Internal forces are projected on the tangent plane (−∇ρ/|∇ρ| is the normal), so they even
// out the triangles without shrinking the surface; the external force pulls each vertex back
// to ρ = iso along the normal, by at most its step, which halves whenever the vertex changes
// side (sign flip). A few Newton steps along ∇ρ end it, so the smoothing leaves every vertex
// on the level set (the steps are at most Δ/2 long). With ctx the iterations run as OpenCL kernels, else in serial C++.
RegularisationReport regularise(Mesh& mesh, const ScalarField& density,
                                const RegularisationOptions& o, const ocl::Context* ctx);

// regularise in three parts, for a caller that runs the device iterations itself without
// waiting (graph/, with ocl::RegularisationWalk on pos4): plan, the iterations on pos4 when
// iterate, then finish, which moves the mesh's vertices, measures and sets the normals. The same
// mesh as regularise with a device, bit for bit.
struct RegularisationPlan {
  RegularisationOptions options;
  RegularisationReport report;       // max_distance_before set
  DeviceFloats packed;               // (ρ, ∇ρ) of the density, 4 floats a node (a CPU device reads it in place)
  bool iterate = false;              // iterations to run (o.iterations > 0, a non-empty mesh)
  std::vector<int> start, nb;        // vertex adjacency (CSR)
  std::vector<float> pos4;           // x, y, z, 0 a vertex: the iterations' input and output
  ocl::PackedLattice lattice;        // values unset: see packed_lattice()
  ocl::RegularisationParams params{};
  ocl::PackedLattice packed_lattice() const {  // the lattice as the kernels see it (this plan's packed)
    ocl::PackedLattice l = lattice;
    l.values = packed.data();
    l.floats = packed.size();
    return l;
  }
};
RegularisationPlan plan_regularisation(const Mesh& mesh, const ScalarField& density, const RegularisationOptions& o);
// The plan's (ρ, ∇ρ) lattice of the density, which needs no mesh: a caller may make it while the
// surface is extracted and hand it to plan_regularisation (which checks its size).
DeviceFloats pack_for_regularisation(const ScalarField& density);
RegularisationPlan plan_regularisation(const Mesh& mesh, const ScalarField& density, const RegularisationOptions& o,
                                       DeviceFloats packed);
RegularisationReport finish_regularisation(Mesh& mesh, const ScalarField& density, RegularisationPlan& plan,
                                           const ocl::RegularisationRun& run);

// Max first-order distance of the mesh's vertices from the level set ρ = iso, Å.
float max_level_set_distance(const Mesh& mesh, const ScalarField& density, float iso);

// Each vertex's neighbours (sorted, unique) in CSR form: start has V + 1 entries.
void vertex_adjacency(const Mesh& mesh, std::vector<int>& start, std::vector<int>& neighbours);

}  // namespace surfdiff
