// Two-way Gradient Vector Flow (SPEC §6, Eq. 4-6): the field that carries source S onto target T.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "nodes/lattice.hpp"  // for Lattice, ScalarField
#include "nodes/vec3.hpp"     // for Vec3

namespace surfdiff {

namespace ocl {
class Buffer;
class Context;
struct GvfEnqueued;
}

struct GvfOptions {
  int iterations = 50;        // Eq. 5 steps (paper: 50, no convergence test in the original); ≥ 0
  float dt = 1.0f / 6.0f;     // time step, lattice units; stable for (0, 1/6]
  float tolerance = 0.0f;     // stop early once the max per-iteration change |v_new − v|
                              // (v is unitless, |v| ≤ 1) falls below it; 0: never
  int check_every = 10;       // with tolerance > 0: residual read back every k iterations; ≥ 1
  // Throws InputError naming the option (--gvf-iterations, --gvf-dt, --gvf-tolerance; check_every,
  // which has none, as GvfOptions::check_every) for a value out of range.
  void validate() const;
};

struct GvfField {
  Lattice lattice;
  // 4 floats per node (x fastest): (vx, vy, vz, b). v is unitless (|v| ≤ 1) and points toward
  // atom centres, like the density gradient (it is not inverted inside T; the mapping applies
  // a per-vertex sign). b = |F~|², stored as exactly 1 at border nodes and 0 elsewhere.
  // Empty when enqueue_two_way_gvf ran without a host copy: the field is then only in `device`
  // (and sample(), at() and b() must not be called).
  std::vector<float> v;
  // When computed with OpenCL and copied to the host: the same v in a device buffer of that
  // context (one float4 per node). Null otherwise.
  std::shared_ptr<const ocl::Buffer> device;
  // When computed with OpenCL: the mapping's walkways in that context, (vx, vy, vz, ρ_S) and
  // (vx, vy, vz, ρ_T) per node (ocl::GvfWalkways), and the content hashes (content_hash) of the
  // two densities, by which deform_onto recognises its reach density as S's or T's. Null and 0
  // otherwise.
  std::shared_ptr<const ocl::Buffer> walkway_source, walkway_target;
  std::uint64_t source_hash = 0, target_hash = 0;
  int iterations = 0;   // iterations actually run
  float residual = 0;   // max |v_new − v| over nodes in the last iteration (0 if none ran)
  // Nodes in the border region of S, of T (each counting the shared ones) and of both.
  std::size_t border_source = 0, border_target = 0, border_both = 0;

  // Trilinear (vx, vy, vz) at a world position (Å); clamped to the lattice's box.
  Vec3 sample(const Vec3& p) const;
  // The stored vector at node (i, j, k).
  Vec3 at(int i, int j, int k) const;
  float b(int i, int j, int k) const { return v[4 * lattice.index(i, j, k) + 3]; }
};

// Border region (a node is in S's border when any of its ≤ 8 adjacent cells is active for S),
// fixed force F~ there (normalised ∇V_S where only S's border is, normalised ∇V_T where only
// T's is, the normalised mean of both unit gradients where both are; 0 at a zero gradient and
// where the two unit gradients cancel, |n_S + n_T| ≤ 1e-6),
// then Jacobi iterations of v ← b·F~ + (1−b)(v + dt·Δv), 6-neighbour Laplacian in lattice
// units, Neumann (clamped) boundary. Node gradients are ScalarField::packed_with_gradient()'s.
// Both densities and masks must be on one lattice (the pair lattice); active_* hold one entry
// per node (Surface::active layout), or std::invalid_argument (a caller's mistake, not bad
// input). ctx == nullptr runs the serial C++ reference.
GvfField two_way_gvf(const ScalarField& density_source, const std::vector<std::uint8_t>& active_source,
                     const ScalarField& density_target, const std::vector<std::uint8_t>& active_target,
                     const GvfOptions& options, const ocl::Context* ctx);

// two_way_gvf on ctx's device, enqueued and flushed, not waited for: a device stage returns at
// once and finishes when commands->done has completed (its host memory: the inputs, which must
// outlive that event, and field.v). Needs options.tolerance == 0 (a fixed iteration count).
// host_copy = false leaves field.v empty and field.device null: the field is then only in its
// walkways, which the mapping walks on from any context sharing their OpenCL context
// (deform_onto refuses it elsewhere, and without a context).
struct GvfPending {
  GvfPending();
  ~GvfPending();
  GvfField field;                              // lattice set; v filled when done completes
  std::unique_ptr<ocl::GvfEnqueued> commands;  // done: the event
};
std::unique_ptr<GvfPending> enqueue_two_way_gvf(const ScalarField& density_source,
                                                const std::vector<std::uint8_t>& active_source,
                                                const ScalarField& density_target,
                                                const std::vector<std::uint8_t>& active_target,
                                                const GvfOptions& options, const ocl::Context& ctx,
                                                bool host_copy = true);
// After commands->done completed: the same GvfField two_way_gvf returns.
GvfField finish_two_way_gvf(GvfPending& pending);

}  // namespace surfdiff
