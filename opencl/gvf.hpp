// OpenCL launcher of the two-way GVF (kernels/gvf.cl): border forces F~, then Eq. 5 steps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "opencl/context.hpp"  // for Context, Buffer

namespace surfdiff::ocl {

// The pair lattice as the kernels see it (no nodes/ types at this layer).
struct GvfGrid {
  int nx = 0, ny = 0, nz = 0;
  float spacing = 1.0f;  // Δ, Å (only the border gradients use it)
  std::size_t nodes() const { return std::size_t(nx) * ny * nz; }
};

// Inputs: nodes() values each, x fastest. Masks: 1 where the cell whose lowest corner is the
// node is active.
struct GvfInput {
  const float* density_source = nullptr;
  const std::uint8_t* active_source = nullptr;
  const float* density_target = nullptr;
  const std::uint8_t* active_target = nullptr;
};

struct GvfSchedule {
  int iterations = 50;
  float dt = 1.0f / 6.0f;  // lattice units
  float tolerance = 0.0f;  // stop when the residual falls below it (0: never)
  int check_every = 10;    // residual read back every k iterations (and after the last)
};

struct GvfRun {
  int iterations = 0;    // iterations run
  float residual = 0;    // max |v_new - v| in the last iteration
  std::uint32_t border_source = 0, border_target = 0, border_both = 0;
  // Wall time of the iterations alone (ms): from the first step's launch, after the border
  // forces are complete, to the last step's completion (its residual read back).
  double iterations_ms = 0;
};

// The mapping's walkways on the device, one float4 per node: (vx, vy, vz, ρ) with ρ the
// source's density (backtracking toward S) or the target's (mapping onto T), packed from the
// GVF's own buffers (kernels/mapping.cl's layout).
struct GvfWalkways {
  Buffer source, target;
};

// Runs the whole GVF on the device and leaves v (one float4 per node: vx, vy, vz, b) in
// `field`, a device buffer of nodes()·16 bytes, for kernels that sample it next; with
// walkways, also the two walkways.
GvfRun gvf_on_device(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
                     const GvfSchedule& schedule, Buffer& field, GvfWalkways* walkways = nullptr);

// gvf_on_device, then the field read back into v (4 floats per node).
GvfRun gvf(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
           const GvfSchedule& schedule, std::vector<float>& v);

// The GVF enqueued and flushed, not waited for (gvf_enqueue). `done` completes when v is on
// the host, the field in `field` and the counters below are filled; run() reads them then.
struct GvfEnqueued {
  GvfEnqueued() = default;
  GvfEnqueued(const GvfEnqueued&) = delete;
  GvfEnqueued& operator=(const GvfEnqueued&) = delete;
  ~GvfEnqueued();
  cl_event done = nullptr;
  Buffer field;           // none when neither read back nor asked for (walkways instead)
  GvfWalkways walkways;   // when asked for
  cl_uint counts[3] = {0, 0, 0};
  cl_uint residual_bits = 0;
  GvfRun counted;   // what is known when enqueued (iterations)
  GvfRun run() const;
};

// gvf's commands, in gvf_on_device's order, without one blocking call: the inputs' host memory
// and v must stay valid until `done` completes. A fixed iteration count only: a schedule with a
// tolerance (an early stop decided on the host) throws Error. read_back = false leaves v empty
// and the field only in `field` (no 16 bytes per node copied to the host). walkways = true packs
// the two walkways too, and then without read_back no `field` at all (nothing else needs it).
std::unique_ptr<GvfEnqueued> gvf_enqueue(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
                                         const GvfSchedule& schedule, std::vector<float>& v,
                                         bool read_back = true, bool walkways = false);

}  // namespace surfdiff::ocl
