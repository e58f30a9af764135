#include "opencl/gvf.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <utility>

namespace surfdiff::ocl {

namespace {

// Work-group shape (w, 1, 1) for the row-major stencil: w a power of two (the residual
// reduction needs one), at least 32, at most 128 and no wider than the rows need or the device
// allows. Measured on PoCL, CALB pair lattice 78×77×80, in one run: (128, 1, 1) 159 ms for 50
// iterations, (16, 4, 1) 226 ms, (8, 8, 1) 257 ms. SURFDIFF_GVF_LOCAL="w,h" overrides it (for
// such measurements).
void stencil_shape(const Context& ctx, int nx, std::size_t local[3]) {
  std::size_t w = 32;
  while (w < std::size_t(nx) && w < 128) w *= 2;
  while (w > 1 && w > ctx.device().max_work_group) w /= 2;
  local[0] = w;
  local[1] = 1;
  local[2] = 1;
  if (const char* e = std::getenv("SURFDIFF_GVF_LOCAL")) {
    std::size_t a = 0, b = 0;
    if (std::sscanf(e, "%zu,%zu", &a, &b) == 2 && a > 0 && b > 0 && (a * b & (a * b - 1)) == 0 &&
        a * b <= ctx.device().max_work_group)
      local[0] = a, local[1] = b;
  }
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
  std::size_t local[3];
  stencil_shape(ctx, grid.nx, local);
  const std::size_t group = local[0] * local[1];
  const std::size_t n3[3] = {std::size_t(grid.nx), std::size_t(grid.ny), std::size_t(grid.nz)};
  const bool early_stop = schedule.tolerance > 0.0f;
  const int every = schedule.check_every > 0 ? schedule.check_every : 1;

  for (int it = 0; it < schedule.iterations; ++it) {
    const bool last = it + 1 == schedule.iterations;
    const bool want_residual = last || (early_stop && (it + 1) % every == 0);
    if (want_residual) {
      ctx.fill_zero(residual);
      step_residual.args(field, other, cl_int(grid.nx), cl_int(grid.ny), cl_int(grid.nz),
                         cl_float(schedule.dt));
      check(clSetKernelArg(step_residual.get(), 6, group * sizeof(cl_float), nullptr),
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
