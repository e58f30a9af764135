// Launcher of kernels/regularisation.cl: iterates the regularisation step on the device.
#pragma once

#include <vector>

#include "opencl/context.hpp"

namespace surfdiff::ocl {

struct PackedLattice {  // a (ρ, ∇ρ) lattice as the kernels see it
  const float* values = nullptr;  // 4 floats per node, x fastest
  std::size_t floats = 0;
  float origin[3] = {0, 0, 0};
  float spacing = 1;
  int nx = 0, ny = 0, nz = 0;
};

struct RegularisationParams {
  float tension, rigidity, force_scale, external_weight, iso, freeze_len, initial_step;
  int iterations;
  int projection_steps;  // Newton steps onto the level set after the iterations
  float max_move;        // longest Newton step, Å
  float stop_move;       // a vertex's Newton steps end after one shorter than this, Å
};

// positions: 4 floats per vertex (x, y, z, 0), updated in place; adjacency in CSR form.
// Returns the iterations run and the number of frozen vertices at the end.
struct RegularisationRun {
  int iterations = 0;
  std::size_t frozen = 0;
};
RegularisationRun regularise(const Context& ctx, std::vector<float>& positions,
                             const std::vector<int>& nb_start, const std::vector<int>& nb,
                             const PackedLattice& density, const RegularisationParams& p);

// regularise one round trip at a time, for callers that do not wait: start() and each
// advance() enqueue their commands (the iterations up to the next frozen count, every fifth
// iteration and the last, then the count's read; at the end the projection and the positions'
// read), flush, and return the event to wait for before the next advance(). advance() returns
// nullptr once the positions are back in `positions`; run() then gives the counts. The
// commands are regularise's, so the positions are the same bit for bit. The buffers copy the
// inputs when made (no blocking write), but for the density lattice on a device that shares the
// host's memory, which it reads in place (Context::view_of) and releases when the positions are
// back: positions, the density's values, ctx and this object must outlive the last event; one
// thread at a time may call it.
class RegularisationWalk {
public:
  RegularisationWalk(const Context& ctx, std::vector<float>& positions, const std::vector<int>& nb_start,
                     const std::vector<int>& nb, const PackedLattice& density, const RegularisationParams& p);
  ~RegularisationWalk();
  RegularisationWalk(const RegularisationWalk&) = delete;
  RegularisationWalk& operator=(const RegularisationWalk&) = delete;
  cl_event start();
  cl_event advance();
  RegularisationRun run() const { return run_; }

private:
  cl_event iterate();
  cl_event project_and_read();
  cl_event flushed_read(const Buffer& from, void* to, std::size_t bytes);

  const Context& ctx_;
  std::vector<float>& positions_;
  PackedLattice density_;
  RegularisationParams p_;
  int n_ = 0, cur_ = 0;
  Buffer pos_[2], lap_, start_, nb_, lattice_, step_, side_, frozen_;
  Kernel umbrella_, step_kernel_;
  std::vector<int> frozen_host_;
  RegularisationRun run_;
  enum class Phase { Idle, Iterating, Reading, Done } phase_ = Phase::Idle;
  cl_event event_ = nullptr;
};

}  // namespace surfdiff::ocl
