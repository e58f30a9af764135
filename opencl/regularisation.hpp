// Launcher of kernels/regularisation.cl: iterates the regularisation step on the device.
#pragma once

#include <vector>

#include "opencl/context.hpp"

namespace surfdiff::ocl {

struct PackedLattice {  // a (ρ, ∇ρ) lattice as the kernels see it
  const std::vector<float>* values = nullptr;  // 4 floats per node, x fastest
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

}  // namespace surfdiff::ocl
