// Two-way Gradient Vector Flow (SPEC §6, paper Eq. 4-6): border forces F~ and the Jacobi
// iteration v <- b·F~ + (1 - b)(v + dt·Lap v) on the pair lattice. OpenCL C 1.2, no extensions.
//
// Layout: one float4 per node, (vx, vy, vz, b), index i + nx·(j + ny·k) (x fastest).
// Border nodes hold v = F~ and b = 1 (F~ is a unit vector, so |F~|^2 = 1 exactly by
// definition); every other node has b = 0. Border nodes therefore never change, and the
// serial reference in nodes/two_way_gvf.cpp evaluates the same expressions in the same order.
#pragma OPENCL FP_CONTRACT OFF

// dV/d(axis) at a node, per Å: central differences, one-sided at the lattice boundary
// (the definition of ScalarField::packed_with_gradient()).
inline float node_derivative(__global const float* f, int i, int j, int k, int axis, int nx,
                             int ny, int nz, float spacing) {
  const int n = axis == 0 ? nx : (axis == 1 ? ny : nz);
  const int c = axis == 0 ? i : (axis == 1 ? j : k);
  if (n < 2) return 0.0f;
  const int lo = max(c - 1, 0), hi = min(c + 1, n - 1);
  int ilo = i, jlo = j, klo = k, ihi = i, jhi = j, khi = k;
  if (axis == 0) { ilo = lo; ihi = hi; }
  else if (axis == 1) { jlo = lo; jhi = hi; }
  else { klo = lo; khi = hi; }
  const float vhi = f[ihi + nx * (jhi + ny * khi)];
  const float vlo = f[ilo + nx * (jlo + ny * klo)];
  return (vhi - vlo) / ((float)(hi - lo) * spacing);
}

// Unit vector, or zero for a (near-)zero vector (surfdiff::normalized()).
inline float3 safe_normalize(float3 g) {
  const float n = sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
  return n > 1e-20f ? (float3)(g.x / n, g.y / n, g.z / n) : (float3)(0.0f, 0.0f, 0.0f);
}

// 1 when any of the (up to 8) cells that have node (i, j, k) as a corner is active.
inline int in_border(__global const uchar* active, int i, int j, int k, int nx, int ny, int nz) {
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const int ci = i - di, cj = j - dj, ck = k - dk;
        if (ci < 0 || cj < 0 || ck < 0 || ci > nx - 2 || cj > ny - 2 || ck > nz - 2) continue;
        if (active[ci + nx * (cj + ny * ck)]) return 1;
      }
  return 0;
}

// v = (F~, b) per node, from the two densities and their active-cell masks. counts[0..2]
// receive the numbers of nodes in S's border, in T's border and in both.
__kernel void gvf_init(__global const float* density_source, __global const uchar* active_source,
                       __global const float* density_target, __global const uchar* active_target,
                       int nx, int ny, int nz, float spacing, __global float4* v,
                       __global uint* counts) {
  const size_t gid = get_global_id(0);
  const size_t nodes = (size_t)nx * (size_t)ny * (size_t)nz;
  if (gid >= nodes) return;
  const int i = (int)(gid % (size_t)nx);
  const int j = (int)((gid / (size_t)nx) % (size_t)ny);
  const int k = (int)(gid / ((size_t)nx * (size_t)ny));
  const int bs = in_border(active_source, i, j, k, nx, ny, nz);
  const int bt = in_border(active_target, i, j, k, nx, ny, nz);
  float3 f = (float3)(0.0f, 0.0f, 0.0f);
  float3 ns = f, nt = f;
  if (bs) {
    ns = safe_normalize((float3)(node_derivative(density_source, i, j, k, 0, nx, ny, nz, spacing),
                                 node_derivative(density_source, i, j, k, 1, nx, ny, nz, spacing),
                                 node_derivative(density_source, i, j, k, 2, nx, ny, nz, spacing)));
    atomic_inc(&counts[0]);
  }
  if (bt) {
    nt = safe_normalize((float3)(node_derivative(density_target, i, j, k, 0, nx, ny, nz, spacing),
                                 node_derivative(density_target, i, j, k, 1, nx, ny, nz, spacing),
                                 node_derivative(density_target, i, j, k, 2, nx, ny, nz, spacing)));
    atomic_inc(&counts[1]);
  }
  if (bs && bt) {
    const float3 m = (float3)(ns.x + nt.x, ns.y + nt.y, ns.z + nt.z);
    // Opposite normals cancel: their mean has no direction (kCancel in two_way_gvf.cpp).
    if (m.x * m.x + m.y * m.y + m.z * m.z > 1e-12f) f = safe_normalize(m);
    atomic_inc(&counts[2]);
  } else if (bs) {
    f = ns;
  } else if (bt) {
    f = nt;
  }
  const float b = (f.x != 0.0f || f.y != 0.0f || f.z != 0.0f) ? 1.0f : 0.0f;
  v[gid] = (float4)(f.x, f.y, f.z, b);
}

// One Jacobi step of Eq. 5 at node (i, j, k); returns the new value. Neumann boundary: a
// neighbour outside the lattice is the node itself (clamped index). Branch-free so that the
// work-group loop vectorises: a border node (b = 1) gets the factor 0, i.e. exactly c.
inline float4 gvf_update(__global const float4* v, int i, int j, int k, int nx, int ny, int nz,
                         float dt) {
  const size_t n = (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
  const float4 c = v[n];
  const size_t sx = 1, sy = (size_t)nx, sz = (size_t)nx * (size_t)ny;
  const float4 xm = v[i > 0 ? n - sx : n], xp = v[i < nx - 1 ? n + sx : n];
  const float4 ym = v[j > 0 ? n - sy : n], yp = v[j < ny - 1 ? n + sy : n];
  const float4 zm = v[k > 0 ? n - sz : n], zp = v[k < nz - 1 ? n + sz : n];
  const float4 lap = xm + xp + ym + yp + zm + zp - 6.0f * c;
  const float step = c.w == 1.0f ? 0.0f : dt;  // border node: v = F~, fixed
  float4 out = c + step * lap;
  out.w = c.w;
  return out;
}

// Launched over (nx, ny, nz) with an explicit local size such as (8, 8, 1).
__kernel void gvf_step(__global const float4* v, __global float4* v_next, int nx, int ny, int nz,
                       float dt) {
  const int i = (int)get_global_id(0), j = (int)get_global_id(1), k = (int)get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  const size_t n = (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
  v_next[n] = gvf_update(v, i, j, k, nx, ny, nz, dt);
}

// gvf_step that also leaves max |v_next - v| (over this launch) in *residual, as the bits of
// a non-negative float (their unsigned order is the float order). The work-group size (x·y)
// must be a power of two and scratch must hold one float per work-item of a group.
__kernel void gvf_step_residual(__global const float4* v, __global float4* v_next, int nx, int ny,
                                int nz, float dt, __local float* scratch,
                                __global uint* residual) {
  const int i = (int)get_global_id(0), j = (int)get_global_id(1), k = (int)get_global_id(2);
  const int lid = (int)(get_local_id(0) + get_local_size(0) * get_local_id(1));
  const int lsize = (int)(get_local_size(0) * get_local_size(1));
  float change = 0.0f;
  if (i < nx && j < ny && k < nz) {
    const size_t n = (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
    const float4 c = v[n];
    const float4 out = gvf_update(v, i, j, k, nx, ny, nz, dt);
    v_next[n] = out;
    const float dx = out.x - c.x, dy = out.y - c.y, dz = out.z - c.z;
    change = sqrt(dx * dx + dy * dy + dz * dz);
  }
  scratch[lid] = change;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int s = lsize / 2; s > 0; s >>= 1) {
    if (lid < s) scratch[lid] = fmax(scratch[lid], scratch[lid + s]);
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0 && scratch[0] > 0.0f) atomic_max(residual, as_uint(scratch[0]));
}
