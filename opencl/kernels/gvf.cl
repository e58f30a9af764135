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

// The sum of the 16 lanes.
inline int lane_sum16(int16 x) {
  const int8 a = x.lo + x.hi;
  const int4 b = a.lo + a.hi;
  const int2 c = b.lo + b.hi;
  return c.x + c.y;
}

// The masks of one work-item's 16 nodes.
typedef struct {
  int16 xm, xp, ym, yp, zm, zp;
  float16 step;  // dt, or 0 at a fixed node
} GvfMasks;

inline GvfMasks gvf_masks_of(int16 f, float dt) {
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

inline GvfMasks gvf_masks(__global const uchar* flags, int n, float dt) {
  return gvf_masks_of(convert_int16(*(__global const uchar16*)(flags + n)), dt);
}

// The neighbour bits of every node (GVF_FIXED is added by gvf_init). 3D launch over the
// lattice, rounded up.
__kernel void gvf_flags(int nx, int ny, int nz, __global uchar* flags) {
  const int i = (int)get_global_id(0), j = (int)get_global_id(1), k = (int)get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  int fl = 0;
  if (i > 0) fl |= GVF_HAS_XM;
  if (i < nx - 1) fl |= GVF_HAS_XP;
  if (j > 0) fl |= GVF_HAS_YM;
  if (j < ny - 1) fl |= GVF_HAS_YP;
  if (k > 0) fl |= GVF_HAS_ZM;
  if (k < nz - 1) fl |= GVF_HAS_ZP;
  flags[i + nx * (j + ny * k)] = (uchar)fl;
}

// 1 (all bits) in the lanes whose node is a corner of an active cell: any of the ≤ 8 cells
// (i − di, j − dj, k − dk), di, dj, dk ∈ {0, 1}, that exist (index ≤ n − 2 and ≥ 0) — the
// neighbour bits tell which exist. active points at node n of a mask padded in front.
inline int16 border16(__global const uchar* active, int n, int nx, int nxny, int16 xm, int16 xp,
                      int16 ym, int16 yp, int16 zm, int16 zp) {
  int16 any = (int16)(0);
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const int16 exists = (di ? xm : xp) & (dj ? ym : yp) & (dk ? zm : zp);
        const int16 a = convert_int16(vload16(0, active + n - di - dj * nx - dk * nxny));
        any |= exists & (a != 0);
      }
  return any;
}

// dρ/d(axis) of nodes n … n+15 along one axis (neighbours at ±stride), per Å: central
// differences, one-sided at the boundary, 0 along an axis of one node — node_derivative() of
// nodes/two_way_gvf.cpp lane by lane, with the same expression.
inline float16 derivative16(__global const float* d, int n, int stride, int16 has_m, int16 has_p,
                            float spacing) {
  const float16 c = vload16(0, d + n);
  const float16 hi = select(c, vload16(0, d + n + stride), has_p);
  const float16 lo = select(c, vload16(0, d + n - stride), has_m);
  const float16 span = convert_float16((has_p & 1) + (has_m & 1)) * spacing;
  return select((hi - lo) / span, (float16)(0.0f), span == 0.0f);
}

// A unit vector, or zero for a (near-)zero vector (surfdiff::normalized()), lane by lane.
inline void normalize16(float16* x, float16* y, float16* z) {
  const float16 n = sqrt(*x * *x + *y * *y + *z * *z);
  const int16 ok = n > 1e-20f;
  *x = select((float16)(0.0f), *x / n, ok);
  *y = select((float16)(0.0f), *y / n, ok);
  *z = select((float16)(0.0f), *z / n, ok);
}

// F~ and the fixed flag of nodes n … n+15 (one work-item each), into the three planes of v and
// the flags (which hold the neighbour bits from gvf_flags; entries past the end are fixed and
// have none, so they stay zero). The densities and masks are padded like the planes (pad
// floats/bytes in front). counts[0..2] receive the numbers of nodes in S's border, in T's
// border and in both, summed per work-group in local memory first.
__kernel void gvf_init(__global const float* density_source, __global const uchar* active_source,
                       __global const float* density_target, __global const uchar* active_target,
                       int nx, int nxny, float spacing, __global float* v, int pad, int stride,
                       __global uchar* flags, __global uint* counts) {
  __local uint group_counts[3];
  if (get_local_id(0) == 0) group_counts[0] = group_counts[1] = group_counts[2] = 0;
  barrier(CLK_LOCAL_MEM_FENCE);

  const int n = (int)get_global_id(0) * 16;
  const int16 fl = convert_int16(*(__global const uchar16*)(flags + n));
  const GvfMasks m = gvf_masks_of(fl, 0.0f);
  const int16 xm = m.xm, xp = m.xp, ym = m.ym, yp = m.yp, zm = m.zm, zp = m.zp;
  const int16 bs = border16(active_source + pad, n, nx, nxny, xm, xp, ym, yp, zm, zp);
  const int16 bt = border16(active_target + pad, n, nx, nxny, xm, xp, ym, yp, zm, zp);
  const float16 zero = (float16)(0.0f);
  float16 fx = zero, fy = zero, fz = zero;
  float16 sx = zero, sy = zero, sz = zero, tx = zero, ty = zero, tz = zero;
  if (any(bs)) {
    __global const float* d = density_source + pad;
    sx = derivative16(d, n, 1, xm, xp, spacing);
    sy = derivative16(d, n, nx, ym, yp, spacing);
    sz = derivative16(d, n, nxny, zm, zp, spacing);
    normalize16(&sx, &sy, &sz);
  }
  if (any(bt)) {
    __global const float* d = density_target + pad;
    tx = derivative16(d, n, 1, xm, xp, spacing);
    ty = derivative16(d, n, nx, ym, yp, spacing);
    tz = derivative16(d, n, nxny, zm, zp, spacing);
    normalize16(&tx, &ty, &tz);
  }
  // Both borders: the mean normal, or none where the two cancel (kCancel in two_way_gvf.cpp).
  float16 mx = sx + tx, my = sy + ty, mz = sz + tz;
  const int16 cancel = !(mx * mx + my * my + mz * mz > 1e-12f);
  normalize16(&mx, &my, &mz);
  mx = select(mx, zero, cancel), my = select(my, zero, cancel), mz = select(mz, zero, cancel);
  const int16 both = bs & bt;
  fx = select(select(select(zero, tx, bt), sx, bs), mx, both);
  fy = select(select(select(zero, ty, bt), sy, bs), my, both);
  fz = select(select(select(zero, tz, bt), sz, bs), mz, both);
  const int16 fixed = (fx != 0.0f) | (fy != 0.0f) | (fz != 0.0f);
  *(__global float16*)(v + pad + n) = fx;
  *(__global float16*)(v + stride + pad + n) = fy;
  *(__global float16*)(v + 2 * stride + pad + n) = fz;
  *(__global uchar16*)(flags + n) = convert_uchar16(fl | (fixed & GVF_FIXED));

  const int16 ones = (int16)(1);
  const int16 cs = bs & ones, ct = bt & ones, cb = both & ones;
  const int ns = (int)lane_sum16(cs), nt = (int)lane_sum16(ct), nb = (int)lane_sum16(cb);
  if (ns) atomic_add(&group_counts[0], (uint)ns);
  if (nt) atomic_add(&group_counts[1], (uint)nt);
  if (nb) atomic_add(&group_counts[2], (uint)nb);
  barrier(CLK_LOCAL_MEM_FENCE);
  if (get_local_id(0) == 0)
    for (int c = 0; c < 3; ++c)
      if (group_counts[c]) atomic_add(&counts[c], group_counts[c]);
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
  // Unrolled: PoCL otherwise keeps six pointer increments and a loop per component (measured
  // 1.07 → 1.44 G voxel-updates/s on the CALB pair lattice, one run).
  __attribute__((opencl_unroll_hint(3))) for (int q = 0; q < 3; ++q) {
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
  __attribute__((opencl_unroll_hint(3))) for (int q = 0; q < 3; ++q) {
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
