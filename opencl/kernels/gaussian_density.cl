// Gaussian density gathered per lattice node (SPEC.md §3), one work-group per brick of nodes.
#pragma OPENCL FP_CONTRACT OFF

// atoms: (x, y, z, 1/(2σ²)); brick_list[brick_start[b] .. brick_start[b+1]) are the atoms whose
// cut-off sphere reaches brick b (nodes/gaussian_density.cpp builds the lists). A brick is 16
// nodes along x times the work-group's extent in y and z; a work-item computes one row of 16
// nodes with float16 arithmetic (explicit vectors: PoCL does not vectorise a loop nested in the
// work-item loop). Each node sums exp(−d²/(2σ²)) over its brick's atoms, keeping those with
// d²/(2σ²) < half_cut2 (= cutoff_sigma²/2).
__kernel void gaussian_density(__global float* rho, int nx, int ny, int nz, float4 origin,
                               float spacing, __global const float4* atoms,
                               __global const int* brick_start, __global const int* brick_list,
                               int bnx, int bny, float half_cut2) {
  const int i0 = (int)get_global_id(0) * 16, j = (int)get_global_id(1), k = (int)get_global_id(2);
  const int brick = (int)get_group_id(0) + bnx * ((int)get_group_id(1) + bny * (int)get_group_id(2));
  const int16 lane = (int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const float16 px = (float16)(origin.x) + convert_float16(lane + i0) * spacing;
  const float py = origin.y + (float)j * spacing, pz = origin.z + (float)k * spacing;
  const int a0 = brick_start[brick], a1 = brick_start[brick + 1];
  float16 sum = (float16)(0.0f);
  for (int a = a0; a < a1; ++a) {
    const float4 at = atoms[brick_list[a]];
    const float16 dx = px - at.x;
    const float dy = py - at.y, dz = pz - at.z;
    const float16 e = (dx * dx + dy * dy + dz * dz) * at.w;
    sum += select((float16)(0.0f), exp(-e), e < half_cut2);
  }
  if (j >= ny || k >= nz) return;
  __global float* row = rho + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
  if (i0 + 16 <= nx) {
    vstore16(sum, 0, row + i0);
  } else {
    float part[16];
    vstore16(sum, 0, part);
    for (int l = 0; l < 16 && i0 + l < nx; ++l) row[i0 + l] = part[l];
  }
}
