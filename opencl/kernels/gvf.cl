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
// A step skips the blocks that still lie further from every border node than the steps taken
// (gvf_distance_*, gvf_wake): they are exactly zero, so the field is the same bit for bit.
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
// border and in both (global atomics: a work-group sum in local memory would need barriers,
// and across a barrier PoCL keeps every work-item's masks in memory; measured twice as slow).
__kernel void gvf_init(__global const float* density_source, __global const uchar* active_source,
                       __global const float* density_target, __global const uchar* active_target,
                       int nx, int nxny, float spacing, __global float* v, int pad, int stride,
                       __global uchar* flags, __global uint* counts) {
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
  if (ns) atomic_add(&counts[0], (uint)ns);
  if (nt) atomic_add(&counts[1], (uint)nt);
  if (nb) atomic_add(&counts[2], (uint)nb);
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

// The steps a node is away from the border: its 6-neighbour (L1) distance in nodes to the
// nearest fixed node, at most 255. After s Jacobi steps v can be non-zero only within s such
// steps of a fixed node (v is F~ at the fixed nodes and 0 elsewhere at the start, and each
// step mixes a node with its six neighbours), so the distance says from which step on a node
// may be non-zero. The L1 distance is separable into passes along x, y and z, each a forward
// and a backward run of d = min(d, previous + 1). They work on d, a byte lattice whose rows
// are padded to pitch (a multiple of 16) so that 16 consecutive x are one aligned uchar16:
// the y and z passes run 16 lines side by side, the x pass 16 nodes of a row at once; the
// z pass leaves the distances without the padding for gvf_wake.

// Lanes shifted up (lane e takes x[e - k]) or down (x[e + k]) by k, 255 shifted in. Vector
// literals of swizzles rather than shuffle(): PoCL calls a scalar library function for a
// uchar16 shuffle.
inline uchar16 shift_up1(uchar16 x) { return (uchar16)((uchar)255, x.s012, x.s3456, x.s789abcde); }
inline uchar16 shift_up2(uchar16 x) { return (uchar16)((uchar2)(255), x.s01234567, x.s89ab, x.scd); }
inline uchar16 shift_up4(uchar16 x) { return (uchar16)((uchar4)(255), x.s01234567, x.s89ab); }
inline uchar16 shift_up8(uchar16 x) { return (uchar16)((uchar8)(255), x.lo); }
inline uchar16 shift_down1(uchar16 x) { return (uchar16)(x.s123, x.s4567, x.s89abcdef, (uchar)255); }
inline uchar16 shift_down2(uchar16 x) { return (uchar16)(x.s23, x.s4567, x.s89abcdef, (uchar2)(255)); }
inline uchar16 shift_down4(uchar16 x) { return (uchar16)(x.s4567, x.s89abcdef, (uchar4)(255)); }
inline uchar16 shift_down8(uchar16 x) { return (uchar16)(x.hi, (uchar8)(255)); }

// min over e' ≤ e of x[e'] + (e − e') (forward) or over e' ≥ e of x[e'] + (e' − e), lane by
// lane, with the run `carry` arriving from the previous vector (255: none).
inline uchar16 run_forward(uchar16 x, uchar carry) {
  const uchar16 ramp = (uchar16)(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16);
  x = min(x, add_sat(shift_up1(x), (uchar16)(1)));
  x = min(x, add_sat(shift_up2(x), (uchar16)(2)));
  x = min(x, add_sat(shift_up4(x), (uchar16)(4)));
  x = min(x, add_sat(shift_up8(x), (uchar16)(8)));
  return min(x, add_sat((uchar16)(carry), ramp));
}

inline uchar16 run_backward(uchar16 x, uchar carry) {
  const uchar16 ramp = (uchar16)(16, 15, 14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1);
  x = min(x, add_sat(shift_down1(x), (uchar16)(1)));
  x = min(x, add_sat(shift_down2(x), (uchar16)(2)));
  x = min(x, add_sat(shift_down4(x), (uchar16)(4)));
  x = min(x, add_sat(shift_down8(x), (uchar16)(8)));
  return min(x, add_sat((uchar16)(carry), ramp));
}

// One work-item per row (j, k): 0 at the fixed nodes, 255 elsewhere and in the padding, then
// the x runs. flags must be readable 15 bytes past the last node.
__kernel void gvf_distance_x(__global const uchar* flags, __global uchar* d, int nx, int ny, int nz,
                             int pitch) {
  const int j = (int)get_global_id(0), k = (int)get_global_id(1);
  if (j >= ny || k >= nz) return;
  const int row = j + ny * k;
  __global const uchar* f = flags + (size_t)nx * (size_t)row;
  __global uchar* r = d + (size_t)pitch * (size_t)row;
  const int16 lane = (int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  uchar carry = 255;
  for (int i = 0; i < pitch; i += 16) {
    const char16 fixed = (vload16(0, f + i) & (uchar16)(GVF_FIXED)) != (uchar16)(0);
    const char16 inside = convert_char16(lane + i < (int16)(nx));
    const uchar16 x = run_forward(select((uchar16)(255), (uchar16)(0), fixed & inside), carry);
    vstore16(x, 0, r + i);
    carry = x.sf;
  }
  carry = 255;
  for (int i = pitch - 16; i >= 0; i -= 16) {
    const uchar16 x = run_backward(vload16(0, r + i), carry);
    vstore16(x, 0, r + i);
    carry = x.s0;
  }
}

// The forward run along `count` vectors `stride` bytes apart from line, 16 lines side by side.
inline void run_lines_forward(__global uchar* line, size_t stride, int count) {
  uchar16 run = (uchar16)(255);
  for (int c = 0; c < count; ++c) {
    __global uchar* at = line + (size_t)c * stride;
    run = min(vload16(0, at), add_sat(run, (uchar16)(1)));
    vstore16(run, 0, at);
  }
}

// The forward and the backward run, in place.
inline void run_lines(__global uchar* line, size_t stride, int count) {
  run_lines_forward(line, stride, count);
  uchar16 run = (uchar16)(255);
  for (int c = count - 1; c >= 0; --c) {
    __global uchar* at = line + (size_t)c * stride;
    run = min(vload16(0, at), add_sat(run, (uchar16)(1)));
    vstore16(run, 0, at);
  }
}

// One work-item per 16 x and one k: the y runs.
__kernel void gvf_distance_y(__global uchar* d, int ny, int nz, int pitch) {
  const int i = (int)get_global_id(0) * 16, k = (int)get_global_id(1);
  if (i >= pitch || k >= nz) return;
  run_lines(d + i + (size_t)pitch * (size_t)ny * (size_t)k, (size_t)pitch, ny);
}

// One work-item per 16 x and one j: the z runs, whose results (the distances) go to `out`
// without the padding, x fastest (nodes i … i + 15 of each row; only those up to nx - 1 of a
// row's last vector, whose other lanes would land on the next row).
__kernel void gvf_distance_z(__global uchar* d, __global uchar* out, int nx, int ny, int nz, int pitch) {
  const int i = (int)get_global_id(0) * 16, j = (int)get_global_id(1);
  if (i >= pitch || j >= ny) return;
  const size_t stride = (size_t)pitch * (size_t)ny;
  __global uchar* line = d + i + (size_t)pitch * (size_t)j;
  run_lines_forward(line, stride, nz);
  uchar16 run = (uchar16)(255);
  for (int k = nz - 1; k >= 0; --k) {
    run = min(vload16(0, line + (size_t)k * stride), add_sat(run, (uchar16)(1)));
    __global uchar* to = out + (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
    if (i + 16 <= nx) {
      vstore16(run, 0, to);
    } else {
      const uchar l[16] = {run.s0, run.s1, run.s2, run.s3, run.s4, run.s5, run.s6, run.s7,
                           run.s8, run.s9, run.sa, run.sb, run.sc, run.sd, run.se, run.sf};
      for (int e = 0; e < nx - i; ++e) to[e] = l[e];
    }
  }
}

// The step from which block b (nodes 16b … 16b + 15) may be non-zero: the least distance of
// its nodes. d holds 0 past the last node, so that a block running past it is always updated.
__kernel void gvf_wake(__global const uchar* d, __global uchar* wake, uint blocks) {
  const uint b = get_global_id(0);
  if (b >= blocks) return;
  const uchar16 x = vload16(b, d);
  const uchar8 m8 = min(x.lo, x.hi);
  const uchar4 m4 = min(m8.lo, m8.hi);
  const uchar2 m2 = min(m4.lo, m4.hi);
  wake[b] = min(m2.x, m2.y);
}

// One step over all planes; launched with one work-item per 16 nodes (no bounds test: the
// padding and the fixed flags past the end absorb the rounded-up items). step is the step's
// number, 1 for the first. A block with wake > step is zero in v and in v_next (see
// gvf_wake): it would compute 0 + dt·(0 + … − 6·0) = +0 and is skipped. v_next holds those
// zeros because such a block was skipped in every earlier step too, so both ping-pong buffers
// must hold every block once: v_next's have not been written before the first step, which is
// launched with every_block = 1 and writes all of them.
__kernel void gvf_step(__global const float* v, __global float* v_next, __global const uchar* flags,
                       int pad, int stride, int nx, int nxny, float dt, __global const uchar* wake,
                       int step, int every_block) {
  const int n = (int)get_global_id(0) * 16;
  if (!every_block && wake[n / 16] > step) return;
  const GvfMasks m = gvf_masks(flags, n, dt);
  float16 old;
  // Unrolled: PoCL otherwise keeps six pointer increments and a loop per component (measured
  // 1.07 → 1.44 G voxel-updates/s on the CALB pair lattice, one run).
  __attribute__((opencl_unroll_hint(3))) for (int q = 0; q < 3; ++q) {
    const int plane = pad + q * stride;
    *(__global float16*)(v_next + plane + n) = gvf_update16(v + plane, n, nx, nxny, &m, &old);
  }
}

// gvf_step over every block that also leaves max |v_next - v| (over this launch) in
// *residual, as the bits of a non-negative float (their unsigned order is the float order).
// Without a work-group reduction: a barrier makes PoCL keep every work-item's values in
// memory across it (this kernel took 1.5 times as long with one, gvf_init 2.3 times; TIM
// 17x17 on PoCL).
__kernel void gvf_step_residual(__global const float* v, __global float* v_next,
                                __global const uchar* flags, int pad, int stride, int nx,
                                int nxny, float dt, __global uint* residual) {
  const int n = (int)get_global_id(0) * 16;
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
  const float r = fmax(c2.lo, c2.hi);
  // *residual only grows: an item whose value does not exceed what it reads there (most, once
  // a large one has landed) leaves it, so few items take the atomic.
  if (r > 0.0f && as_uint(r) > *(volatile __global const uint*)residual) atomic_max(residual, as_uint(r));
}

// The planes into one float4 per node, (vx, vy, vz, b), for the mapping kernels.
__kernel void gvf_pack(__global const float* v, __global const uchar* flags, int pad, int stride,
                       uint nodes, __global float4* field) {
  const uint n = get_global_id(0);
  if (n >= nodes) return;
  field[n] = (float4)(v[pad + n], v[stride + pad + n], v[2 * stride + pad + n],
                      (flags[n] & GVF_FIXED) ? 1.0f : 0.0f);
}

// The mapping's two walkways straight from the planes, one float4 per node: (vx, vy, vz, ρ_S)
// for backtracking toward S and (vx, vy, vz, ρ_T) for mapping onto T, ρ from the GVF's own
// padded density inputs (node n at pad + n, as in the planes); the same values as gvf_pack
// followed by map_pack (kernels/mapping.cl) with each density, in one pass.
__kernel void gvf_pack_walkways(__global const float* v, int pad, int stride, uint nodes,
                                __global const float* density_source, __global const float* density_target,
                                __global float4* walkway_source, __global float4* walkway_target) {
  const uint n = get_global_id(0);
  if (n >= nodes) return;
  const float vx = v[pad + n], vy = v[stride + pad + n], vz = v[2 * stride + pad + n];
  walkway_source[n] = (float4)(vx, vy, vz, density_source[pad + n]);
  walkway_target[n] = (float4)(vx, vy, vz, density_target[pad + n]);
}
