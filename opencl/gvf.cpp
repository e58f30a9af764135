#include "opencl/gvf.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "opencl/blocking_waits.hpp"

namespace surfdiff::ocl {

namespace {

constexpr std::size_t kNodesPerItem = 16;  // float16 per work-item (kernels/gvf.cl)

// Work-items per group of the stencil launches: a power of two, capped by the device. On PoCL
// (CALB pair lattice 78×77×80, 50 iterations, one run) 16…256 items per group measured within
// noise of each other; 256 keeps the group count low.
// SURFDIFF_GVF_LOCAL=w overrides it (for such measurements).
std::size_t stencil_local(const Context& ctx) {
  std::size_t w = 256;
  if (const char* e = std::getenv("SURFDIFF_GVF_LOCAL")) {
    const std::size_t a = std::strtoul(e, nullptr, 10);
    if (a > 0 && (a & (a - 1)) == 0) w = a;
  }
  while (w > 1 && w > ctx.device().max_work_group) w /= 2;
  return w;
}

// The GVF's commands on one in-order queue, in the order gvf_on_device issues them. blocking:
// every read and write waits (gvf_on_device); otherwise none does (gvf_enqueue), and the host
// memory they use must stay valid until the last command completes.
class GvfCommands {
public:
  GvfCommands(const Context& ctx, const GvfGrid& grid, bool blocking)
      : ctx_(ctx), grid_(grid), blocking_(blocking), nodes_(grid.nodes()), local_(stencil_local(ctx)) {
    // The three planes of v (layout in kernels/gvf.cl): each `launched` nodes (all items of the
    // rounded-up launch) between two zeroed pads of ≥ one lattice plane + 32 floats.
    const std::size_t per_group = local_ * kNodesPerItem;
    launched_ = (nodes_ + per_group - 1) / per_group * per_group;
    plane_ = std::size_t(grid.nx) * std::size_t(grid.ny);
    pad_ = (plane_ + 32 + 15) / 16 * 16;
    stride_ = launched_ + 2 * pad_;
  }

  // Border forces F~ into v, the neighbour flags; the three border counts read into c.
  void border_forces(const GvfInput& in, cl_uint* c);
  // The Eq. 5 iterations; the residual's bits read into *bits whenever one is wanted.
  void iterations(const GvfSchedule& schedule, GvfRun& run, cl_uint* bits);
  // v packed into field (one float4 per node).
  void pack(Buffer& field) const;
  // The two walkways from v and the density inputs (border_forces keeps them for this).
  void pack_walkways(GvfWalkways& w) const;

private:
  Buffer planes() const;
  // The step from which each block of 16 nodes may be non-zero (gvf_wake in kernels/gvf.cl).
  Buffer wake() const;
  Buffer padded_upload(const void* data, std::size_t element) const;
  void zero_bytes(const Buffer& b, std::size_t offset, std::size_t bytes) const;
  void read(const Buffer& b, void* data, std::size_t bytes) const {
    if (blocking_) note_blocking_wait();
    check(clEnqueueReadBuffer(ctx_.queue(), b.get(), blocking_ ? CL_TRUE : CL_FALSE, 0, bytes, data, 0,
                              nullptr, nullptr),
          "clEnqueueReadBuffer");
  }

  const Context& ctx_;
  GvfGrid grid_;
  bool blocking_;
  std::size_t nodes_, local_, launched_ = 0, plane_ = 0, pad_ = 0, stride_ = 0;
  Buffer v_, flags_, density_source_, density_target_;
};

Buffer GvfCommands::wake() const {
  const int nx = grid_.nx, ny = grid_.ny, nz = grid_.nz;
  const int pitch = (nx + 15) / 16 * 16;
  Buffer d = ctx_.buffer(std::size_t(pitch) * ny * nz);
  const std::size_t l3[3] = {16, 4, 1};
  Kernel x = ctx_.kernel("gvf.cl", "gvf_distance_x");
  x.args(flags_, d, nx, ny, nz, cl_int(pitch));
  const std::size_t rows[3] = {std::size_t(ny), std::size_t(nz), 1};
  ctx_.launch3d(x, rows, l3);
  Kernel y = ctx_.kernel("gvf.cl", "gvf_distance_y");
  y.args(d, ny, nz, cl_int(pitch));
  const std::size_t xz[3] = {std::size_t(pitch / 16), std::size_t(nz), 1};
  ctx_.launch3d(y, xz, l3);
  Buffer distance = ctx_.buffer(launched_);
  zero_bytes(distance, nodes_, launched_ - nodes_);
  Kernel z = ctx_.kernel("gvf.cl", "gvf_distance_z");
  z.args(d, distance, nx, ny, nz, cl_int(pitch));
  const std::size_t xy[3] = {std::size_t(pitch / 16), std::size_t(ny), 1};
  ctx_.launch3d(z, xy, l3);
  const std::size_t blocks = launched_ / kNodesPerItem;
  Buffer w = ctx_.buffer(blocks);
  Kernel reduce = ctx_.kernel("gvf.cl", "gvf_wake");
  reduce.args(distance, w, cl_uint(blocks));
  ctx_.launch(reduce, blocks, 64);
  return w;  // the queue keeps d and distance until the last kernel has run
}

Buffer GvfCommands::planes() const {
  Buffer b = ctx_.buffer(3 * stride_ * sizeof(float));
  for (std::size_t q = 0; q < 3; ++q) {
    ctx_.fill_zero(b, q * stride_ * sizeof(float), pad_ * sizeof(float));
    ctx_.fill_zero(b, (q * stride_ + pad_ + nodes_) * sizeof(float), (stride_ - pad_ - nodes_) * sizeof(float));
  }
  return b;
}

void GvfCommands::zero_bytes(const Buffer& b, std::size_t offset, std::size_t bytes) const {
  if (bytes == 0) return;
  const cl_uchar zero = 0;
  check(clEnqueueFillBuffer(ctx_.queue(), b.get(), &zero, 1, offset, bytes, 0, nullptr, nullptr),
        "clEnqueueFillBuffer");
}

// Inputs padded like the planes: the init kernel loads neighbours unconditionally.
Buffer GvfCommands::padded_upload(const void* data, std::size_t element) const {
  const std::size_t padded = pad_ + launched_ + pad_;
  Buffer b = ctx_.buffer(padded * element, CL_MEM_READ_ONLY);
  zero_bytes(b, 0, pad_ * element);
  if (blocking_) note_blocking_wait();
  check(clEnqueueWriteBuffer(ctx_.queue(), b.get(), blocking_ ? CL_TRUE : CL_FALSE, pad_ * element,
                             nodes_ * element, data, 0, nullptr, nullptr),
        "clEnqueueWriteBuffer");
  zero_bytes(b, (pad_ + nodes_) * element, (padded - pad_ - nodes_) * element);
  return b;
}

void GvfCommands::border_forces(const GvfInput& in, cl_uint* c) {
  v_ = planes();
  flags_ = ctx_.buffer(launched_ + 16);  // gvf_distance_x reads a row's last 16 at once
  density_source_ = padded_upload(in.density_source, sizeof(float));
  density_target_ = padded_upload(in.density_target, sizeof(float));
  const Buffer& ds = density_source_;
  const Buffer& dt = density_target_;
  const Buffer as = padded_upload(in.active_source, 1);
  const Buffer at = padded_upload(in.active_target, 1);
  // Neighbour bits of the nodes; the entries past the end: fixed, no neighbours.
  const cl_uchar fixed = 64;  // GVF_FIXED in kernels/gvf.cl
  check(clEnqueueFillBuffer(ctx_.queue(), flags_.get(), &fixed, 1, nodes_, launched_ - nodes_, 0, nullptr,
                            nullptr),
        "clEnqueueFillBuffer(flags)");
  Kernel neighbours = ctx_.kernel("gvf.cl", "gvf_flags");
  neighbours.args(cl_int(grid_.nx), cl_int(grid_.ny), cl_int(grid_.nz), flags_);
  const std::size_t n3[3] = {std::size_t(grid_.nx), std::size_t(grid_.ny), std::size_t(grid_.nz)};
  const std::size_t l3[3] = {16, 4, 1};
  ctx_.launch3d(neighbours, n3, l3);
  Buffer counts = ctx_.buffer(3 * sizeof(cl_uint));
  ctx_.fill_zero(counts);
  Kernel init = ctx_.kernel("gvf.cl", "gvf_init");
  init.args(ds, as, dt, at, cl_int(grid_.nx), cl_int(plane_), cl_float(grid_.spacing), v_, cl_int(pad_),
            cl_int(stride_), flags_, counts);
  ctx_.launch(init, launched_ / kNodesPerItem, local_);
  read(counts, c, 3 * sizeof(cl_uint));  // released buffers live on until their commands end
}

void GvfCommands::iterations(const GvfSchedule& schedule, GvfRun& run, cl_uint* bits) {
  if (schedule.iterations <= 0) return;
  Buffer other = planes();
  // A single step is the residual's, which skips nothing.
  const Buffer wake_step = schedule.iterations > 1 ? wake() : Buffer();
  Buffer residual = ctx_.buffer(sizeof(cl_uint));
  Kernel step = ctx_.kernel("gvf.cl", "gvf_step");
  Kernel step_residual = ctx_.kernel("gvf.cl", "gvf_step_residual");
  const bool early_stop = schedule.tolerance > 0.0f;
  const int every = schedule.check_every > 0 ? schedule.check_every : 1;
  const cl_int c_pad = cl_int(pad_), c_stride = cl_int(stride_), nx = grid_.nx, nxny = cl_int(plane_);
  const std::size_t items = launched_ / kNodesPerItem;
  const auto t0 = std::chrono::steady_clock::now();  // the border forces ended with a blocking read
  for (int it = 0; it < schedule.iterations; ++it) {
    const bool last = it + 1 == schedule.iterations;
    const bool want_residual = last || (early_stop && (it + 1) % every == 0);
    if (want_residual) {
      ctx_.fill_zero(residual);
      step_residual.args(v_, other, flags_, c_pad, c_stride, nx, nxny, cl_float(schedule.dt), residual);
      ctx_.launch(step_residual, items, local_);
    } else {
      // The first step writes every block of `other`, so that both buffers hold each (kernels/gvf.cl).
      step.args(v_, other, flags_, c_pad, c_stride, nx, nxny, cl_float(schedule.dt), wake_step, cl_int(it + 1),
                cl_int(it == 0));
      ctx_.launch(step, items, local_);
    }
    std::swap(v_, other);
    run.iterations = it + 1;
    if (want_residual) {
      read(residual, bits, sizeof(cl_uint));
      if (!blocking_) continue;  // gvf_enqueue: a fixed count, no early stop
      std::memcpy(&run.residual, bits, sizeof(cl_uint));
      if (early_stop && run.residual < schedule.tolerance) break;
    }
  }
  // The last iteration always reads its residual back (blocking): all steps are complete.
  if (blocking_) run.iterations_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void GvfCommands::pack(Buffer& field) const {
  Kernel pack = ctx_.kernel("gvf.cl", "gvf_pack");
  pack.args(v_, flags_, cl_int(pad_), cl_int(stride_), cl_uint(nodes_), field);
  ctx_.launch(pack, nodes_, 64);
}

void GvfCommands::pack_walkways(GvfWalkways& w) const {
  if (!w.source.get()) w.source = ctx_.buffer(nodes_ * 4 * sizeof(float));
  if (!w.target.get()) w.target = ctx_.buffer(nodes_ * 4 * sizeof(float));
  Kernel pack = ctx_.kernel("gvf.cl", "gvf_pack_walkways");
  pack.args(v_, cl_int(pad_), cl_int(stride_), cl_uint(nodes_), density_source_, density_target_, w.source, w.target);
  ctx_.launch(pack, nodes_, 64);
}

}  // namespace

GvfRun gvf_on_device(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
                     const GvfSchedule& schedule, Buffer& field, GvfWalkways* walkways) {
  GvfRun run;
  field = ctx.buffer(std::max<std::size_t>(1, grid.nodes()) * 4 * sizeof(float));
  if (grid.nodes() == 0) return run;
  GvfCommands commands(ctx, grid, true);
  cl_uint c[3] = {0, 0, 0};
  commands.border_forces(in, c);  // blocking: the inputs may be released after this
  run.border_source = c[0], run.border_target = c[1], run.border_both = c[2];
  cl_uint bits = 0;
  commands.iterations(schedule, run, &bits);
  commands.pack(field);
  if (walkways) commands.pack_walkways(*walkways);
  return run;
}

GvfRun gvf(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
           const GvfSchedule& schedule, std::vector<float>& v) {
  Buffer field;
  const GvfRun run = gvf_on_device(ctx, grid, in, schedule, field);
  v.assign(grid.nodes() * 4, 0.0f);
  ctx.download(field, v);
  return run;
}

GvfEnqueued::~GvfEnqueued() {
  if (done) clReleaseEvent(done);
}

GvfRun GvfEnqueued::run() const {
  GvfRun r = counted;
  r.border_source = counts[0], r.border_target = counts[1], r.border_both = counts[2];
  if (r.iterations > 0) std::memcpy(&r.residual, &residual_bits, sizeof(residual_bits));
  return r;
}

std::unique_ptr<GvfEnqueued> gvf_enqueue(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
                                         const GvfSchedule& schedule, std::vector<float>& v, bool read_back,
                                         bool walkways) {
  if (schedule.tolerance > 0.0f)
    throw Error("gvf_enqueue: an early stop (tolerance > 0) needs the residual on the host; use gvf_on_device");
  auto e = std::make_unique<GvfEnqueued>();
  const bool field = read_back || !walkways;
  const std::size_t bytes = std::max<std::size_t>(1, grid.nodes()) * 4 * sizeof(float);
  if (field) e->field = ctx.buffer(bytes);
  if (walkways) e->walkways.source = ctx.buffer(bytes), e->walkways.target = ctx.buffer(bytes);
  v.clear();
  if (read_back) v.assign(grid.nodes() * 4, 0.0f);
  if (grid.nodes() > 0) {
    GvfCommands commands(ctx, grid, false);
    commands.border_forces(in, e->counts);
    commands.iterations(schedule, e->counted, &e->residual_bits);
    if (field) commands.pack(e->field);
    if (walkways) commands.pack_walkways(e->walkways);
  }
  if (v.empty())
    check(clEnqueueMarkerWithWaitList(ctx.queue(), 0, nullptr, &e->done), "clEnqueueMarkerWithWaitList");
  else
    check(clEnqueueReadBuffer(ctx.queue(), e->field.get(), CL_FALSE, 0, v.size() * sizeof(float), v.data(), 0,
                              nullptr, &e->done),
          "clEnqueueReadBuffer(field)");
  check(clFlush(ctx.queue()), "clFlush");
  return e;
}

}  // namespace surfdiff::ocl
