#include "opencl/regularisation.hpp"

#include <numeric>

#include "opencl/blocking_waits.hpp"

namespace surfdiff::ocl {

RegularisationWalk::RegularisationWalk(const Context& ctx, std::vector<float>& positions,
                                       const std::vector<int>& nb_start, const std::vector<int>& nb,
                                       const PackedLattice& density, const RegularisationParams& p)
    : ctx_(ctx), positions_(positions), density_(density), p_(p), n_(int(positions.size() / 4)) {
  if (n_ == 0) return;
  const std::size_t bytes = positions.size() * sizeof(float);
  pos_[0] = ctx.copy_of(positions.data(), bytes);
  pos_[1] = ctx.buffer(bytes);
  lap_ = ctx.buffer(bytes);
  start_ = ctx.copy_of(nb_start.data(), nb_start.size() * sizeof(int), CL_MEM_READ_ONLY);
  const int none = 0;  // a mesh without edges still gets a buffer
  nb_ = nb.empty() ? ctx.copy_of(&none, sizeof none, CL_MEM_READ_ONLY)
                   : ctx.copy_of(nb.data(), nb.size() * sizeof(int), CL_MEM_READ_ONLY);
  // In place on a CPU device: a copy of a CALB member's 6.9 MB lattice costs 2.7 ms of the
  // calling thread (fresh pages and the copy).
  lattice_ = ctx.view_of(density.values, density.floats * sizeof(float));
  const std::vector<float> steps(std::size_t(n_), p.initial_step);
  const std::vector<int> zeros(std::size_t(n_), 0);
  step_ = ctx.copy_of(steps.data(), steps.size() * sizeof(float));
  side_ = ctx.copy_of(zeros.data(), zeros.size() * sizeof(int));
  frozen_ = ctx.copy_of(zeros.data(), zeros.size() * sizeof(int));
  frozen_host_.assign(std::size_t(n_), 0);
  umbrella_ = ctx.kernel("regularisation.cl", "umbrella");
  step_kernel_ = ctx.kernel("regularisation.cl", "regularise_step");
}

RegularisationWalk::~RegularisationWalk() {
  if (event_) clReleaseEvent(event_);
}

cl_event RegularisationWalk::flushed_read(const Buffer& from, void* to, std::size_t bytes) {
  cl_event e = nullptr;
  check(clEnqueueReadBuffer(ctx_.queue(), from.get(), CL_FALSE, 0, bytes, to, 0, nullptr, &e),
        "clEnqueueReadBuffer(regularisation)");
  if (event_) clReleaseEvent(event_);
  event_ = e;
  check(clFlush(ctx_.queue()), "clFlush");
  return e;
}

// The iterations up to the next frozen count (every fifth and the last), then its read.
cl_event RegularisationWalk::iterate() {
  const cl_float4 origin = {{density_.origin[0], density_.origin[1], density_.origin[2], 0}};
  do {
    umbrella_.args(pos_[cur_], start_, nb_, lap_, cl_int(n_));
    ctx_.launch(umbrella_, std::size_t(n_), 64);
    step_kernel_.args(pos_[cur_], lap_, start_, nb_, lattice_, origin, cl_float(density_.spacing),
                      cl_int(density_.nx), cl_int(density_.ny), cl_int(density_.nz), step_, side_, frozen_,
                      pos_[1 - cur_], cl_float(p_.tension), cl_float(p_.rigidity), cl_float(p_.force_scale),
                      cl_float(p_.external_weight), cl_float(p_.iso), cl_float(p_.freeze_len), cl_int(n_));
    ctx_.launch(step_kernel_, std::size_t(n_), 64);
    cur_ = 1 - cur_;
    ++run_.iterations;
  } while (run_.iterations % 5 != 0 && run_.iterations < p_.iterations);
  return flushed_read(frozen_, frozen_host_.data(), frozen_host_.size() * sizeof(int));
}

// The Newton steps onto the level set, then the positions' read.
cl_event RegularisationWalk::project_and_read() {
  phase_ = Phase::Reading;
  if (p_.projection_steps > 0) {
    const cl_float4 origin = {{density_.origin[0], density_.origin[1], density_.origin[2], 0}};
    Kernel project = ctx_.kernel("regularisation.cl", "project_to_level_set");
    project.args(pos_[cur_], lattice_, origin, cl_float(density_.spacing), cl_int(density_.nx),
                 cl_int(density_.ny), cl_int(density_.nz), cl_float(p_.iso), cl_float(p_.max_move),
                 cl_float(p_.stop_move), cl_int(p_.projection_steps), cl_int(n_));
    ctx_.launch(project, std::size_t(n_), 64);
  }
  return flushed_read(pos_[cur_], positions_.data(), positions_.size() * sizeof(float));
}

cl_event RegularisationWalk::start() {
  if (n_ == 0) {
    phase_ = Phase::Done;
    return nullptr;
  }
  phase_ = Phase::Iterating;
  return p_.iterations > 0 ? iterate() : project_and_read();
}

cl_event RegularisationWalk::advance() {
  if (phase_ == Phase::Reading) {
    phase_ = Phase::Done;
    lattice_ = Buffer();  // no command reads it now: the density's values may go
  }
  if (phase_ != Phase::Iterating) return nullptr;
  run_.frozen = std::size_t(std::accumulate(frozen_host_.begin(), frozen_host_.end(), 0L));
  if (run_.frozen == std::size_t(n_) || run_.iterations >= p_.iterations) return project_and_read();
  return iterate();
}

RegularisationRun regularise(const Context& ctx, std::vector<float>& positions,
                             const std::vector<int>& nb_start, const std::vector<int>& nb,
                             const PackedLattice& density, const RegularisationParams& p) {
  RegularisationWalk walk(ctx, positions, nb_start, nb, density, p);
  for (cl_event e = walk.start(); e; e = walk.advance()) {
    note_blocking_wait();
    check(clWaitForEvents(1, &e), "clWaitForEvents(regularisation)");
  }
  return walk.run();
}

}  // namespace surfdiff::ocl
