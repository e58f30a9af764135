// Two-way Gradient Vector Flow (SPEC §6, paper Eq. 4-6): border forces F~ and the Jacobi
// iteration v <- b·F~ + (1 - b)(v + dt·Lap v) on the pair lattice. OpenCL C 1.2, no extensions.
//
// Layouts. While iterating, v lives as three planes (vx, vy, vz) of `stride` floats each; node
// n = i + nx·(j + ny·k) (x fastest) is float pad + n of its plane, and the `pad` floats before
// and after the nodes are zero. A work-item updates 16 consecutive nodes of each plane with
// float16 arithmetic: its neighbours' loads are contiguous and unconditional (the padding
// absorbs the ones past the ends) and the Neumann boundary is a select on values by per-node
// flags, so PoCL emits straight vector code (measured: bench/, GVF section). The consumers
// (mapping.cl) get one float4 per node, (vx, vy, vz, b), from gvf_pack.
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

// Per-node flags, written by gvf_init and read by every step: which of the six neighbours lie
// inside the lattice, and whether the node is a border node (held fixed). Nodes past the end
// (the launch is rounded up) are fixed.
#define GVF_HAS_XM 1
#define GVF_HAS_XP 2
#define GVF_HAS_YM 4
#define GVF_HAS_YP 8
#define GVF_HAS_ZM 16
#define GVF_HAS_ZP 32
#define GVF_FIXED 64

// F~ per node and the node's flags, from the two densities and their active-cell masks, into
// the three planes of v. counts[0..2] receive the numbers of nodes in S's border, in T's border
// and in both. Launched over all flag entries (≥ nodes).
__kernel void gvf_init(__global const float* density_source, __global const uchar* active_source,
                       __global const float* density_target, __global const uchar* active_target,
                       int nx, int ny, int nz, float spacing, __global float* v, int pad,
                       int stride, __global uchar* flags, __global uint* counts) {
  const size_t gid = get_global_id(0);
  const size_t nodes = (size_t)nx * (size_t)ny * (size_t)nz;
  if (gid >= nodes) {
    flags[gid] = (uchar)GVF_FIXED;
    return;
  }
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
  const int fixed = f.x != 0.0f || f.y != 0.0f || f.z != 0.0f;
  v[pad + gid] = f.x;
  v[stride + pad + gid] = f.y;
  v[2 * stride + pad + gid] = f.z;
  int fl = fixed ? GVF_FIXED : 0;
  if (i > 0) fl |= GVF_HAS_XM;
  if (i < nx - 1) fl |= GVF_HAS_XP;
  if (j > 0) fl |= GVF_HAS_YM;
  if (j < ny - 1) fl |= GVF_HAS_YP;
  if (k > 0) fl |= GVF_HAS_ZM;
  if (k < nz - 1) fl |= GVF_HAS_ZP;
  flags[gid] = (uchar)fl;
}

// The masks of one work-item's 16 nodes.
typedef struct {
  int16 xm, xp, ym, yp, zm, zp;
  float16 step;  // dt, or 0 at a fixed node
} GvfMasks;

inline GvfMasks gvf_masks(__global const uchar* flags, int n, float dt) {
  const int16 f = convert_int16(*(__global const uchar16*)(flags + n));
  GvfMasks m;
  m.xm = (f & GVF_HAS_XM) != 0;
  m.xp = (f & GVF_HAS_XP) != 0;
  m.ym = (f & GVF_HAS_YM) != 0;
  m.yp = (f & GVF_HAS_YP) != 0;
  m.zm = (f & GVF_HAS_ZM) != 0;
  m.zp = (f & GVF_HAS_ZP) != 0;
  m.step = select((float16)(dt), (float16)(0.0f), (f & GVF_FIXED) != 0);
  return m;
}

// One Jacobi step of Eq. 5 for nodes n … n+15 (n a multiple of 16) of the plane p (already
// offset by pad); returns the new values and leaves the old ones in *old. A neighbour outside
// the lattice is the node itself (Neumann); a fixed node gets the factor 0, i.e. exactly c.
// The x neighbours come from the aligned blocks either side by shuffles (fewer split loads).
inline float16 gvf_update16(__global const float* p, int n, int nx, int nxny, const GvfMasks* m,
                            float16* old) {
  const uint16 take_m = (uint16)(15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30);
  const uint16 take_p = (uint16)(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
  const float16 c = *(__global const float16*)(p + n);
  const float16 before = *(__global const float16*)(p + n - 16);
  const float16 after = *(__global const float16*)(p + n + 16);
  const float16 xm = select(c, shuffle2(before, c, take_m), m->xm);
  const float16 xp = select(c, shuffle2(c, after, take_p), m->xp);
  const float16 ym = select(c, vload16(0, p + n - nx), m->ym);
  const float16 yp = select(c, vload16(0, p + n + nx), m->yp);
  const float16 zm = select(c, vload16(0, p + n - nxny), m->zm);
  const float16 zp = select(c, vload16(0, p + n + nxny), m->zp);
  const float16 lap = xm + xp + ym + yp + zm + zp - 6.0f * c;
  *old = c;
  return c + m->step * lap;
}

// One step over all planes; launched with one work-item per 16 nodes (no bounds test: the
// padding and the fixed flags past the end absorb the rounded-up items).
__kernel void gvf_step(__global const float* v, __global float* v_next, __global const uchar* flags,
                       int pad, int stride, int nx, int nxny, float dt) {
  const int n = (int)get_global_id(0) * 16;
  const GvfMasks m = gvf_masks(flags, n, dt);
  float16 old;
  for (int q = 0; q < 3; ++q) {
    const int plane = pad + q * stride;
    *(__global float16*)(v_next + plane + n) = gvf_update16(v + plane, n, nx, nxny, &m, &old);
  }
}

// gvf_step that also leaves max |v_next - v| (over this launch) in *residual, as the bits of
// a non-negative float (their unsigned order is the float order). The work-group size must be
// a power of two and scratch must hold one float per work-item of a group.
__kernel void gvf_step_residual(__global const float* v, __global float* v_next,
                                __global const uchar* flags, int pad, int stride, int nx,
                                int nxny, float dt, __local float* scratch,
                                __global uint* residual) {
  const int n = (int)get_global_id(0) * 16;
  const int lid = (int)get_local_id(0);
  const int lsize = (int)get_local_size(0);
  const GvfMasks m = gvf_masks(flags, n, dt);
  float16 sq = (float16)(0.0f);
  for (int q = 0; q < 3; ++q) {
    const int plane = pad + q * stride;
    float16 old;
    const float16 out = gvf_update16(v + plane, n, nx, nxny, &m, &old);
    *(__global float16*)(v_next + plane + n) = out;
    const float16 d = out - old;
    sq += d * d;
  }
  const float16 c16 = sqrt(sq);
  const float8 c8 = fmax(c16.lo, c16.hi);
  const float4 c4 = fmax(c8.lo, c8.hi);
  const float2 c2 = fmax(c4.lo, c4.hi);
  scratch[lid] = fmax(c2.lo, c2.hi);
  barrier(CLK_LOCAL_MEM_FENCE);
  for (int s = lsize / 2; s > 0; s >>= 1) {
    if (lid < s) scratch[lid] = fmax(scratch[lid], scratch[lid + s]);
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0 && scratch[0] > 0.0f) atomic_max(residual, as_uint(scratch[0]));
}

// The planes into one float4 per node, (vx, vy, vz, b), for the mapping kernels.
__kernel void gvf_pack(__global const float* v, __global const uchar* flags, int pad, int stride,
                       uint nodes, __global float4* field) {
  const uint n = get_global_id(0);
  if (n >= nodes) return;
  field[n] = (float4)(v[pad + n], v[stride + pad + n], v[2 * stride + pad + n],
                      (flags[n] & GVF_FIXED) ? 1.0f : 0.0f);
}
