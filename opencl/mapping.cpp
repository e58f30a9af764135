#include "opencl/mapping.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "opencl/blocking_waits.hpp"
#include "opencl/error.hpp"

namespace surfdiff::ocl {

Buffer walkway(const Context& ctx, const MapGrid& grid, const Buffer& field, const Buffer& reach) {
  const std::size_t nodes = grid.nodes();
  Buffer out = ctx.buffer(nodes * 4 * sizeof(cl_float));
  Kernel pack = ctx.kernel("mapping.cl", "map_pack");
  pack.args(field, reach, out, cl_uint(nodes));
  ctx.launch(pack, nodes, 64);
  return out;
}

Buffer walkway_enqueued(const Context& ctx, const MapGrid& grid, const Buffer& field, const std::vector<float>& reach) {
  const std::size_t nodes = grid.nodes();
  const Buffer reach_buffer = ctx.copy_of(reach.data(), reach.size() * sizeof(float), CL_MEM_READ_ONLY);
  Buffer out = ctx.buffer(nodes * 4 * sizeof(cl_float));
  Kernel pack = ctx.kernel("mapping.cl", "map_pack");
  pack.args(field, reach_buffer, out, cl_uint(nodes));
  ctx.launch(pack, nodes, 64);  // the queue keeps reach_buffer until the kernel has run
  return out;
}

Buffer walkway_copied(const Context& ctx, const std::vector<float>& packed) {
  return ctx.copy_of(packed.data(), packed.size() * sizeof(float), CL_MEM_READ_ONLY);
}

MapWalk::MapWalk(const Context& ctx, const MapGrid& grid, const Buffer& walkway, const std::vector<float>& start,
                 const MapSchedule& schedule)
    : ctx_(ctx), grid_(grid), walkway_(walkway), schedule_(schedule), n_(start.size() / 3) {
  run_.pos_g.assign(4 * n_, 0.0f);
  run_.status.assign(n_, 0);
  run_.steps.assign(n_, 0);
  run_.crossings.assign(n_, 0);
  for (std::size_t v = 0; v < n_; ++v)
    for (int a = 0; a < 3; ++a) run_.pos_g[4 * v + a] = start[3 * v + a];
}

MapWalk::~MapWalk() {
  if (event_) clReleaseEvent(event_);
}

void MapWalk::hold(cl_event e) {
  if (event_) clReleaseEvent(event_);
  event_ = e;
}

cl_event MapWalk::read_frozen() {
  cl_event e = nullptr;
  check(clEnqueueReadBuffer(ctx_.queue(), frozen_.get(), CL_FALSE, 0, sizeof(done_vertices_), &done_vertices_, 0,
                            nullptr, &e),
        "clEnqueueReadBuffer(frozen)");
  hold(e);
  check(clFlush(ctx_.queue()), "clFlush");
  return e;
}

cl_event MapWalk::read_end_state() {
  state_host_.resize(4 * n_);
  check(clEnqueueReadBuffer(ctx_.queue(), pos_.get(), CL_FALSE, 0, run_.pos_g.size() * sizeof(float),
                            run_.pos_g.data(), 0, nullptr, nullptr),
        "clEnqueueReadBuffer(positions)");
  cl_event e = nullptr;
  check(clEnqueueReadBuffer(ctx_.queue(), state_.get(), CL_FALSE, 0, state_host_.size() * sizeof(cl_int),
                            state_host_.data(), 0, nullptr, &e),
        "clEnqueueReadBuffer(state)");
  hold(e);
  check(clFlush(ctx_.queue()), "clFlush");
  return e;
}

cl_event MapWalk::start() {
  if (n_ == 0) {
    phase_ = Phase::Done;
    return nullptr;
  }
  pos_ = ctx_.copy_of(run_.pos_g.data(), run_.pos_g.size() * sizeof(float));
  walk_ = ctx_.buffer(n_ * 2 * sizeof(cl_float));
  last_ = ctx_.buffer(n_ * 4 * sizeof(cl_float));
  state_ = ctx_.buffer(n_ * 4 * sizeof(cl_int));
  frozen_ = ctx_.buffer(sizeof(cl_uint));
  ctx_.fill_zero(frozen_);
  Kernel init = ctx_.kernel("mapping.cl", "map_init");
  // |∇ρ| ≤ √3·reach_max/Δ: each axis derivative at a node is a difference of two values in
  // [0, reach_max] over at least one spacing, the interpolated gradient a convex combination of
  // those; 1 % more covers their float rounding (of the order of 1e-6).
  const float gradient_bound = 1.01f * std::sqrt(3.0f) * grid_.reach_max / grid_.spacing;
  init.args(pos_, walk_, last_, state_, walkway_, cl_float(grid_.ox), cl_float(grid_.oy), cl_float(grid_.oz),
            cl_float(1.0f / grid_.spacing), cl_float(grid_.spacing), cl_int(grid_.nx), cl_int(grid_.ny),
            cl_int(grid_.nz), cl_float(schedule_.iso), cl_float(schedule_.initial_step),
            cl_float(schedule_.freeze_bound), cl_float(gradient_bound), frozen_, cl_uint(n_));
  ctx_.launch(init, n_, 64);
  const int wanted = schedule_.vertices_per_item;
  if (wanted < 0 || wanted > 2)
    throw std::invalid_argument("MapSchedule::vertices_per_item must be 0, 1 or 2, not " + std::to_string(wanted));
  per_item_ = wanted ? std::size_t(wanted) : (ctx_.device().gpu ? 1 : 2);
  steps_ = per_item_ == 1 ? ctx_.kernel("mapping.cl", "map_steps") : ctx_.kernel("mapping.cl", "map_steps_x2");
  chunk_ = std::max(1, schedule_.check_every);
  phase_ = Phase::Walking;
  return read_frozen();
}

// After the last event: another launch while vertices move and steps are left (the chunk
// doubles once fewer than 1 % move), then the end state's read, then nothing.
cl_event MapWalk::advance() {
  if (phase_ == Phase::Reading) {
    for (std::size_t v = 0; v < n_; ++v) {
      run_.crossings[v] = state_host_[4 * v + 0];
      run_.status[v] = state_host_[4 * v + 1];
      run_.steps[v] = state_host_[4 * v + 2];
    }
    phase_ = Phase::Done;
  }
  if (phase_ != Phase::Walking) return nullptr;
  const cl_uint count = cl_uint(n_);
  if (taken_ >= schedule_.max_iterations || done_vertices_ >= count) {
    phase_ = Phase::Reading;
    return read_end_state();
  }
  if (std::size_t(count - done_vertices_) * 100 < n_ && chunk_ < (1 << 20)) chunk_ *= 2;
  chunk_ = std::min(chunk_, schedule_.max_iterations - taken_);
  steps_.args(pos_, walk_, last_, state_, walkway_, cl_float(grid_.ox), cl_float(grid_.oy), cl_float(grid_.oz),
              cl_float(1.0f / grid_.spacing), cl_int(grid_.nx), cl_int(grid_.ny), cl_int(grid_.nz),
              cl_float(schedule_.iso), cl_float(schedule_.freeze_bound), cl_int(chunk_), frozen_, count);
  ctx_.launch(steps_, (n_ + per_item_ - 1) / per_item_, 64);
  taken_ += chunk_;
  ++run_.launches;
  return read_frozen();
}

MapRun MapWalk::take() { return std::move(run_); }

MapRun deform_on_device(const Context& ctx, const MapGrid& grid, const Buffer& walkway,
                        const std::vector<float>& start, const MapSchedule& schedule) {
  MapWalk walk(ctx, grid, walkway, start, schedule);
  for (cl_event e = walk.start(); e; e = walk.advance()) {
    note_blocking_wait();
    check(clWaitForEvents(1, &e), "clWaitForEvents(mapping)");
  }
  return walk.take();
}

}  // namespace surfdiff::ocl
