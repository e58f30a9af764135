#include "opencl/regularisation.hpp"

#include <numeric>

namespace surfdiff::ocl {

RegularisationRun regularise(const Context& ctx, std::vector<float>& positions,
                             const std::vector<int>& nb_start, const std::vector<int>& nb,
                             const PackedLattice& density, const RegularisationParams& p) {
  const int n = int(positions.size() / 4);
  RegularisationRun run;
  if (n == 0) return run;
  Buffer pos[2] = {ctx.upload(positions), ctx.buffer(positions.size() * sizeof(float))};
  Buffer lap = ctx.buffer(positions.size() * sizeof(float));
  Buffer d_start = ctx.upload(nb_start, CL_MEM_READ_ONLY);
  Buffer d_nb = ctx.upload(nb, CL_MEM_READ_ONLY);
  Buffer d_density = ctx.upload(*density.values, CL_MEM_READ_ONLY);
  Buffer step = ctx.upload(std::vector<float>(std::size_t(n), p.initial_step));
  Buffer side = ctx.upload(std::vector<int>(std::size_t(n), 0));
  Buffer frozen = ctx.upload(std::vector<int>(std::size_t(n), 0));
  Kernel umbrella = ctx.kernel("regularisation.cl", "umbrella");
  Kernel step_k = ctx.kernel("regularisation.cl", "regularise_step");
  const cl_float4 origin = {{density.origin[0], density.origin[1], density.origin[2], 0}};

  int cur = 0;
  std::vector<int> frozen_host(static_cast<std::size_t>(n));
  for (int it = 0; it < p.iterations; ++it) {
    umbrella.args(pos[cur], d_start, d_nb, lap, cl_int(n));
    ctx.launch(umbrella, std::size_t(n), 64);
    step_k.args(pos[cur], lap, d_start, d_nb, d_density, origin, cl_float(density.spacing),
                cl_int(density.nx), cl_int(density.ny), cl_int(density.nz), step, side, frozen,
                pos[1 - cur], cl_float(p.tension), cl_float(p.rigidity), cl_float(p.force_scale),
                cl_float(p.external_weight), cl_float(p.iso), cl_float(p.freeze_len), cl_int(n));
    ctx.launch(step_k, std::size_t(n), 64);
    cur = 1 - cur;
    run.iterations = it + 1;
    if ((it + 1) % 5 == 0 || it + 1 == p.iterations) {
      ctx.download(frozen, frozen_host);
      run.frozen = std::size_t(std::accumulate(frozen_host.begin(), frozen_host.end(), 0L));
      if (run.frozen == std::size_t(n)) break;
    }
  }
  if (p.projection_steps > 0) {
    Kernel project = ctx.kernel("regularisation.cl", "project_to_level_set");
    project.args(pos[cur], d_density, origin, cl_float(density.spacing), cl_int(density.nx),
                 cl_int(density.ny), cl_int(density.nz), cl_float(p.iso), cl_float(p.max_move), cl_float(p.stop_move),
                 cl_int(p.projection_steps), cl_int(n));
    ctx.launch(project, std::size_t(n), 64);
  }
  ctx.download(pos[cur], positions);
  return run;
}

}  // namespace surfdiff::ocl
