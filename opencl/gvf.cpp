#include "opencl/gvf.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace surfdiff::ocl {

namespace {

constexpr std::size_t kNodesPerItem = 16;  // float16 per work-item (kernels/gvf.cl)

// Work-items per group of the stencil launches: a power of two (the residual reduction needs
// one), capped by the device. On PoCL (CALB pair lattice 78×77×80, 50 iterations, one run)
// 16…256 items per group measured within noise of each other; 256 keeps the group count low.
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

}  // namespace

GvfRun gvf_on_device(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
                     const GvfSchedule& schedule, Buffer& field) {
  const std::size_t nodes = grid.nodes();
  GvfRun run;
  field = ctx.buffer(std::max<std::size_t>(1, nodes) * 4 * sizeof(float));
  if (nodes == 0) return run;

  // The three planes of v (layout in kernels/gvf.cl): each `launched` nodes (all items of the
  // rounded-up launch) between two zeroed pads of ≥ one lattice plane + 32 floats.
  const std::size_t local = stencil_local(ctx);
  const std::size_t per_group = local * kNodesPerItem;
  const std::size_t launched = (nodes + per_group - 1) / per_group * per_group;
  const std::size_t plane = std::size_t(grid.nx) * std::size_t(grid.ny);
  const std::size_t pad = (plane + 32 + 15) / 16 * 16;
  const std::size_t stride = launched + 2 * pad;
  const std::size_t bytes = 3 * stride * sizeof(float);
  auto planes = [&] {
    Buffer b = ctx.buffer(bytes);
    for (std::size_t q = 0; q < 3; ++q) {
      ctx.fill_zero(b, q * stride * sizeof(float), pad * sizeof(float));
      ctx.fill_zero(b, (q * stride + pad + nodes) * sizeof(float), (stride - pad - nodes) * sizeof(float));
    }
    return b;
  };
  Buffer v = planes();
  Buffer flags = ctx.buffer(launched);
  const cl_int c_pad = cl_int(pad), c_stride = cl_int(stride), nx = grid.nx, nxny = cl_int(plane);
  {
    // Inputs padded like the planes: the init kernel loads neighbours unconditionally.
    const std::size_t padded = pad + launched + pad;
    auto zero_bytes = [&](const Buffer& b, std::size_t offset, std::size_t bytes) {
      const cl_uchar zero = 0;
      check(clEnqueueFillBuffer(ctx.queue(), b.get(), &zero, 1, offset, bytes, 0, nullptr, nullptr),
            "clEnqueueFillBuffer");
    };
    auto padded_upload = [&](const void* data, std::size_t element) {
      Buffer b = ctx.buffer(padded * element, CL_MEM_READ_ONLY);
      zero_bytes(b, 0, pad * element);
      ctx.write(b, data, nodes * element, pad * element);
      zero_bytes(b, (pad + nodes) * element, (padded - pad - nodes) * element);
      return b;
    };
    Buffer ds = padded_upload(in.density_source, sizeof(float));
    Buffer dt = padded_upload(in.density_target, sizeof(float));
    Buffer as = padded_upload(in.active_source, 1);
    Buffer at = padded_upload(in.active_target, 1);
    // Neighbour bits of the nodes; the entries past the end: fixed, no neighbours.
    const cl_uchar fixed = 64;  // GVF_FIXED in kernels/gvf.cl
    check(clEnqueueFillBuffer(ctx.queue(), flags.get(), &fixed, 1, nodes, launched - nodes, 0,
                              nullptr, nullptr),
          "clEnqueueFillBuffer(flags)");
    Kernel neighbours = ctx.kernel("gvf.cl", "gvf_flags");
    neighbours.args(cl_int(grid.nx), cl_int(grid.ny), cl_int(grid.nz), flags);
    const std::size_t n3[3] = {std::size_t(grid.nx), std::size_t(grid.ny), std::size_t(grid.nz)};
    const std::size_t l3[3] = {16, 4, 1};
    ctx.launch3d(neighbours, n3, l3);
    Buffer counts = ctx.buffer(3 * sizeof(cl_uint));
    ctx.fill_zero(counts);
    Kernel init = ctx.kernel("gvf.cl", "gvf_init");
    init.args(ds, as, dt, at, nx, nxny, cl_float(grid.spacing), v, c_pad, c_stride, flags, counts);
    ctx.launch(init, launched / kNodesPerItem, local);
    cl_uint c[3] = {0, 0, 0};
    ctx.read(counts, c, sizeof(c));  // blocking: the inputs may be released after this
    run.border_source = c[0];
    run.border_target = c[1];
    run.border_both = c[2];
  }

  if (schedule.iterations > 0) {
    Buffer other = planes();
    Buffer residual = ctx.buffer(sizeof(cl_uint));
    Kernel step = ctx.kernel("gvf.cl", "gvf_step");
    Kernel step_residual = ctx.kernel("gvf.cl", "gvf_step_residual");
    const bool early_stop = schedule.tolerance > 0.0f;
    const int every = schedule.check_every > 0 ? schedule.check_every : 1;
    const std::size_t items = launched / kNodesPerItem;
    const auto t0 = std::chrono::steady_clock::now();  // the init ended with a blocking read
    for (int it = 0; it < schedule.iterations; ++it) {
      const bool last = it + 1 == schedule.iterations;
      const bool want_residual = last || (early_stop && (it + 1) % every == 0);
      if (want_residual) {
        ctx.fill_zero(residual);
        step_residual.args(v, other, flags, c_pad, c_stride, nx, nxny, cl_float(schedule.dt));
        check(clSetKernelArg(step_residual.get(), 8, local * sizeof(cl_float), nullptr),
              "clSetKernelArg(scratch)");
        step_residual.arg(9, residual);
        ctx.launch(step_residual, items, local);
      } else {
        step.args(v, other, flags, c_pad, c_stride, nx, nxny, cl_float(schedule.dt));
        ctx.launch(step, items, local);
      }
      std::swap(v, other);
      run.iterations = it + 1;
      if (want_residual) {
        cl_uint bits = 0;
        ctx.read(residual, &bits, sizeof(bits));
        std::memcpy(&run.residual, &bits, sizeof(bits));
        if (early_stop && run.residual < schedule.tolerance) break;
      }
    }
    // The last iteration always reads its residual back (blocking): all steps are complete.
    run.iterations_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  Kernel pack = ctx.kernel("gvf.cl", "gvf_pack");
  pack.args(v, flags, c_pad, c_stride, cl_uint(nodes), field);
  ctx.launch(pack, nodes, 64);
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

}  // namespace surfdiff::ocl
