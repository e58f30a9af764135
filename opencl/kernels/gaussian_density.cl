// Gaussian density gathered per lattice node from atoms binned on a coarse grid (SPEC.md §3).
#pragma OPENCL FP_CONTRACT OFF

// atoms: (x, y, z, 1/(2σ²)) sorted by bin; bin_start has nbins+1 entries.
// Each node sums exp(−d²/(2σ²)) over the atoms of the 27 bins around its own bin, keeping
// those with d²/(2σ²) < half_cut2 (= cutoff_sigma²/2).
__kernel void gaussian_density(__global float* rho, int nx, int ny, int nz, float4 origin,
                               float spacing, __global const float4* atoms,
                               __global const int* bin_start, int bx, int by, int bz,
                               float4 bin_origin, float bin_size, float half_cut2) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  const float3 p = origin.xyz + (float3)((float)i, (float)j, (float)k) * spacing;
  const int cx = (int)floor((p.x - bin_origin.x) / bin_size);
  const int cy = (int)floor((p.y - bin_origin.y) / bin_size);
  const int cz = (int)floor((p.z - bin_origin.z) / bin_size);
  float sum = 0.0f;
  for (int dz = -1; dz <= 1; ++dz) {
    const int z = cz + dz;
    if (z < 0 || z >= bz) continue;
    for (int dy = -1; dy <= 1; ++dy) {
      const int y = cy + dy;
      if (y < 0 || y >= by) continue;
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = cx + dx;
        if (x < 0 || x >= bx) continue;
        const int b = x + bx * (y + by * z);
        for (int a = bin_start[b]; a < bin_start[b + 1]; ++a) {
          const float4 at = atoms[a];
          const float3 d = p - at.xyz;
          const float e = (d.x * d.x + d.y * d.y + d.z * d.z) * at.w;
          if (e < half_cut2) sum += exp(-e);
        }
      }
    }
  }
  rho[i + nx * (j + ny * k)] = sum;
}
