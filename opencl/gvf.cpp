#include "opencl/gvf.hpp"

#include <cstring>
#include <utility>

namespace surfdiff::ocl {

namespace {

// Work-group width along x for the row-major stencil: a power of two (the residual reduction
// needs one), at least 32, at most 128 (TOOLCHAIN.md: (128,1,1) beat PoCL's own choice) and
// no wider than the rows need or the device allows.
std::size_t stencil_width(const Context& ctx, int nx) {
  std::size_t w = 32;
  while (w < std::size_t(nx) && w < 128) w *= 2;
  while (w > 1 && w > ctx.device().max_work_group) w /= 2;
  return w;
}

}  // namespace

GvfRun gvf_on_device(const Context& ctx, const GvfGrid& grid, const GvfInput& in,
                     const GvfSchedule& schedule, Buffer& field) {
  const std::size_t nodes = grid.nodes();
  GvfRun run;
  field = ctx.buffer(nodes * 4 * sizeof(float));
  if (nodes == 0) return run;

  {
    Buffer ds = ctx.buffer(nodes * sizeof(float), CL_MEM_READ_ONLY);
    Buffer dt = ctx.buffer(nodes * sizeof(float), CL_MEM_READ_ONLY);
    Buffer as = ctx.buffer(nodes, CL_MEM_READ_ONLY);
    Buffer at = ctx.buffer(nodes, CL_MEM_READ_ONLY);
    ctx.write(ds, in.density_source, nodes * sizeof(float));
    ctx.write(dt, in.density_target, nodes * sizeof(float));
    ctx.write(as, in.active_source, nodes);
    ctx.write(at, in.active_target, nodes);
    Buffer counts = ctx.buffer(3 * sizeof(cl_uint));
    ctx.fill_zero(counts);
    Kernel init = ctx.kernel("gvf.cl", "gvf_init");
    init.args(ds, as, dt, at, cl_int(grid.nx), cl_int(grid.ny), cl_int(grid.nz),
              cl_float(grid.spacing), field, counts);
    ctx.launch(init, nodes, 64);
    cl_uint c[3] = {0, 0, 0};
    ctx.read(counts, c, sizeof(c));  // blocking: the inputs may be released after this
    run.border_source = c[0];
    run.border_target = c[1];
    run.border_both = c[2];
  }
  if (schedule.iterations <= 0) return run;

  Buffer other = ctx.buffer(nodes * 4 * sizeof(float));
  Buffer residual = ctx.buffer(sizeof(cl_uint));
  Kernel step = ctx.kernel("gvf.cl", "gvf_step");
  Kernel step_residual = ctx.kernel("gvf.cl", "gvf_step_residual");
  const std::size_t width = stencil_width(ctx, grid.nx);
  const std::size_t n3[3] = {std::size_t(grid.nx), std::size_t(grid.ny), std::size_t(grid.nz)};
  const std::size_t local[3] = {width, 1, 1};
  const bool early_stop = schedule.tolerance > 0.0f;
  const int every = schedule.check_every > 0 ? schedule.check_every : 1;

  for (int it = 0; it < schedule.iterations; ++it) {
    const bool last = it + 1 == schedule.iterations;
    const bool want_residual = last || (early_stop && (it + 1) % every == 0);
    if (want_residual) {
      ctx.fill_zero(residual);
      step_residual.args(field, other, cl_int(grid.nx), cl_int(grid.ny), cl_int(grid.nz),
                         cl_float(schedule.dt));
      check(clSetKernelArg(step_residual.get(), 6, width * sizeof(cl_float), nullptr),
            "clSetKernelArg(scratch)");
      step_residual.arg(7, residual);
      ctx.launch3d(step_residual, n3, local);
    } else {
      step.args(field, other, cl_int(grid.nx), cl_int(grid.ny), cl_int(grid.nz),
                cl_float(schedule.dt));
      ctx.launch3d(step, n3, local);
    }
    std::swap(field, other);
    run.iterations = it + 1;
    if (want_residual) {
      cl_uint bits = 0;
      ctx.read(residual, &bits, sizeof(bits));
      std::memcpy(&run.residual, &bits, sizeof(bits));
      if (early_stop && run.residual < schedule.tolerance) break;
    }
  }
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
