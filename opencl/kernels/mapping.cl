// Mapping deformation (SPEC §7): every vertex walks along sign·normalize(v) of the two-way GVF
// until it has crossed the isosurface of the `reach` density often enough that its step fell
// below the freeze bound. One work-item per vertex. OpenCL C 1.2, no extensions.
//
// Lattice buffer `walkway`: one float4 per node, (vx, vy, vz, ρ): the GVF vector and the reach
// density, so that one trilinear sample per step gives both the direction of the next move
// and the side of the isosurface the last move ended on. Origin (ox, oy, oz), node spacing
// `spacing` (= 1/inv_spacing), index i + nx·(j + ny·k).
// Per-vertex state (buffers, index = vertex):
//   pos   float4  (x, y, z, g): position in Å, g = net path length in Å
//   walk  float2  (step, sign): current step length in Å, sign −1 inside reach (ρ > iso), +1 outside
//   last  float4  (unit direction of the last move, valid): valid = 1 when that move did not
//                 cross the isosurface
//   state int4    (crossings, status, steps, 0), status:
//                 0 moving; 1 frozen after a crossing with a step below the freeze bound
//                 (converged); 2 stalled on a zero-length field vector; 3 trapped: the move
//                 turned by more than 90° without a crossing, i.e. the point reached a sink of
//                 sign·v away from the isosurface (a cavity or GVF saddle); 4 left the lattice.
//                 2-4 are frozen and not converged.
// nodes/mapping.cpp holds the serial reference with the same expressions in the same order.
#pragma OPENCL FP_CONTRACT OFF

#define STATUS_MOVING 0
#define STATUS_FROZEN 1
#define STATUS_STALLED 2
#define STATUS_TRAPPED 3
#define STATUS_OUTSIDE 4

// Clamped cell index and fraction of a lattice coordinate; NaN maps to 0 (fmax returns the
// other argument), so no index ever leaves the lattice.
inline void locate(float u, int n, int* i, float* f) {
  if (n < 2) {
    *i = 0;
    *f = 0.0f;
    return;
  }
  u = fmin(fmax(u, 0.0f), (float)(n - 1));
  const int c = min((int)u, n - 2);
  *i = c;
  *f = u - (float)c;
}

inline size_t node(int i, int j, int k, int nx, int ny) {
  return (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
}

// Trilinear interpolation of all four channels at lattice coordinates (ux, uy, uz).
__attribute__((always_inline)) inline float4 sample(__global const float4* f, float ux, float uy, float uz, int nx, int ny,
                     int nz) {
  int i, j, k;
  float fx, fy, fz;
  locate(ux, nx, &i, &fx);
  locate(uy, ny, &j, &fy);
  locate(uz, nz, &k, &fz);
  // The corners as offsets from (i, j, k): one node on along each axis of two or more nodes
  // (locate keeps the cell inside), none along an axis of one.
  const __global float4* c = f + node(i, j, k, nx, ny);
  const size_t di = nx > 1 ? 1 : 0, dj = ny > 1 ? (size_t)nx : 0, dk = nz > 1 ? (size_t)nx * (size_t)ny : 0;
  const float4 c00 = c[0] * (1.0f - fx) + c[di] * fx;
  const float4 c10 = c[dj] * (1.0f - fx) + c[dj + di] * fx;
  const float4 c01 = c[dk] * (1.0f - fx) + c[dk + di] * fx;
  const float4 c11 = c[dk + dj] * (1.0f - fx) + c[dk + dj + di] * fx;
  const float4 c0 = c00 * (1.0f - fy) + c10 * fy;
  const float4 c1 = c01 * (1.0f - fy) + c11 * fy;
  return c0 * (1.0f - fz) + c1 * fz;
}

// dρ/d(axis) along one lattice axis at a node, per Å (ScalarField::packed_with_gradient()'s
// definition): the central difference of the ρ (.w) of the nodes at offsets ±stride, one-sided
// at the faces; c is the node's coordinate on that axis of n nodes (0 when n < 2).
__attribute__((always_inline)) inline float axis_derivative(__global const float4* f, size_t at, int c, int n,
                                                            size_t stride, float spacing) {
  const int lo = max(c - 1, 0), hi = min(c + 1, n - 1);
  const float vhi = f[at + (size_t)(hi - c) * stride].w, vlo = f[at - (size_t)(c - lo) * stride].w;
  return n < 2 ? 0.0f : (vhi - vlo) / ((float)(hi - lo) * spacing);
}

// Trilinearly interpolated node gradient of ρ (ScalarField::gradient()), per Å: the corners in
// the serial reference's order (x fastest), each weight ((wx·wy)·wz), each sum in that order.
// Unrolled and without branches, so that a CPU device runs work-items side by side.
__attribute__((always_inline)) inline float3 sample_gradient(__global const float4* f, float ux, float uy,
                                                             float uz, int nx, int ny, int nz, float spacing) {
  int i, j, k;
  float fx, fy, fz;
  locate(ux, nx, &i, &fx);
  locate(uy, ny, &j, &fy);
  locate(uz, nz, &k, &fz);
  const size_t sy = (size_t)nx, sz = (size_t)nx * (size_t)ny;
  float3 g = (float3)(0.0f, 0.0f, 0.0f);
#pragma unroll
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const int ii = min(i + di, nx - 1), jj = min(j + dj, ny - 1), kk = min(k + dk, nz - 1);
    const float w = (di ? fx : 1.0f - fx) * (dj ? fy : 1.0f - fy) * (dk ? fz : 1.0f - fz);
    const size_t at = node(ii, jj, kk, nx, ny);
    g.x = g.x + axis_derivative(f, at, ii, nx, 1, spacing) * w;
    g.y = g.y + axis_derivative(f, at, jj, ny, sy, spacing) * w;
    g.z = g.z + axis_derivative(f, at, kk, nz, sz, spacing) * w;
  }
  return g;
}

// walkway = (field.xyz, reach) per node, for a GVF left on the device.
__kernel void map_pack(__global const float4* field, __global const float* reach,
                       __global float4* walkway, uint nodes) {
  const size_t gid = get_global_id(0);
  if (gid >= nodes) return;
  const float4 v = field[gid];
  walkway[gid] = (float4)(v.x, v.y, v.z, reach[gid]);
}

// Start state: sign from the side of reach's isosurface; a vertex whose first-order distance
// |ρ − iso| / |∇ρ| is below freeze_bound is frozen at once (counted in *frozen). gradient_bound
// ≥ every |∇ρ| (MapGrid::reach_max): where even it leaves the distance above freeze_bound, the
// test fails for the gradient as well (a product of floats grows with its factor), and the
// gradient's 48 loads are not needed.
__kernel void map_init(__global float4* pos, __global float2* walk, __global float4* last,
                       __global int4* state, __global const float4* walkway, float ox, float oy,
                       float oz, float inv_spacing, float spacing, int nx, int ny, int nz,
                       float iso, float initial_step, float freeze_bound, float gradient_bound,
                       __global uint* frozen, uint n) {
  const size_t gid = get_global_id(0);
  if (gid >= n) return;
  float4 p = pos[gid];
  const float ux = (p.x - ox) * inv_spacing, uy = (p.y - oy) * inv_spacing,
              uz = (p.z - oz) * inv_spacing;
  const float rho = sample(walkway, ux, uy, uz, nx, ny, nz).w;
  int status = STATUS_MOVING;
  if (fabs(rho - iso) < freeze_bound * gradient_bound) {
    const float3 g = sample_gradient(walkway, ux, uy, uz, nx, ny, nz, spacing);
    const float gn = sqrt(g.x * g.x + g.y * g.y + g.z * g.z);
    if (fabs(rho - iso) < freeze_bound * gn) {
      status = STATUS_FROZEN;
      atomic_inc(frozen);
    }
  }
  p.w = 0.0f;
  pos[gid] = p;
  walk[gid] = (float2)(initial_step, rho > iso ? -1.0f : 1.0f);
  last[gid] = (float4)(0.0f, 0.0f, 0.0f, 0.0f);
  state[gid] = (int4)(0, status, 0, 0);
}

// One vertex's walk state, as the buffers hold it, and q = the sample at its position.
typedef struct {
  float4 p, m, q;
  float2 w;
  int4 s;
} Walker;

// One step of a moving vertex: the serial reference's loop body. Returns whether it still moves
// (a vertex that stalls, is trapped, leaves the lattice or freezes gets its status and stops).
__attribute__((always_inline)) inline bool walker_step(Walker* v, __global const float4* walkway,
                                                       float ox, float oy, float oz,
                                                       float inv_spacing, int nx, int ny, int nz,
                                                       float iso, float freeze_bound) {
  const float4 q = v->q;
  const float len = sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(len > 1e-20f)) {  // zero-length field: no move, no NaN
    v->s.y = STATUS_STALLED;
    return false;
  }
  const float dx = (q.x / len) * v->w.y, dy = (q.y / len) * v->w.y, dz = (q.z / len) * v->w.y;
  if (v->m.w != 0.0f && dx * v->m.x + dy * v->m.y + dz * v->m.z < 0.0f) {
    v->s.y = STATUS_TRAPPED;
    return false;
  }
  v->p.x = v->p.x + dx * v->w.x;
  v->p.y = v->p.y + dy * v->w.x;
  v->p.z = v->p.z + dz * v->w.x;
  v->p.w = v->p.w + ((v->s.x & 1) ? -v->w.x : v->w.x);
  v->s.z += 1;
  const float ux = (v->p.x - ox) * inv_spacing, uy = (v->p.y - oy) * inv_spacing,
              uz = (v->p.z - oz) * inv_spacing;
  if (!(ux >= 0.0f && uy >= 0.0f && uz >= 0.0f && ux <= (float)(nx - 1) && uy <= (float)(ny - 1) &&
        uz <= (float)(nz - 1))) {
    v->s.y = STATUS_OUTSIDE;
    return false;
  }
  v->q = sample(walkway, ux, uy, uz, nx, ny, nz);
  if ((v->q.w > iso) != (v->w.y < 0.0f)) {  // crossed reach's isosurface
    v->w.y = -v->w.y;
    v->w.x = v->w.x * 0.5f;
    v->s.x += 1;
    v->m.w = 0.0f;
    if (v->w.x < freeze_bound) {
      v->s.y = STATUS_FROZEN;
      return false;
    }
  } else {
    v->m = (float4)(dx, dy, dz, 1.0f);
  }
  return true;
}

// Vertex gid's state and its first sample; false (nothing loaded) when it does not move.
__attribute__((always_inline)) inline bool walker_load(Walker* v, size_t gid, uint n,
                                                       __global const float4* pos,
                                                       __global const float2* walk,
                                                       __global const float4* last,
                                                       __global const int4* state,
                                                       __global const float4* walkway, float ox,
                                                       float oy, float oz, float inv_spacing,
                                                       int nx, int ny, int nz) {
  if (gid >= n) return false;
  v->s = state[gid];
  if (v->s.y != STATUS_MOVING) return false;
  v->p = pos[gid];
  v->w = walk[gid];
  v->m = last[gid];
  v->q = sample(walkway, (v->p.x - ox) * inv_spacing, (v->p.y - oy) * inv_spacing,
                (v->p.z - oz) * inv_spacing, nx, ny, nz);
  return true;
}

// Back into the buffers; a vertex that stopped in this launch counts once in *frozen.
__attribute__((always_inline)) inline void walker_store(const Walker* v, size_t gid,
                                                        __global float4* pos, __global float2* walk,
                                                        __global float4* last, __global int4* state,
                                                        __global uint* frozen) {
  if (v->s.y != STATUS_MOVING) atomic_inc(frozen);
  pos[gid] = v->p;
  walk[gid] = v->w;
  last[gid] = v->m;
  state[gid] = v->s;
}

// Up to `count` steps for every moving vertex; a vertex that freezes, stalls, is trapped or
// leaves the lattice increments *frozen once (the host stops launching when all n have).
// One vertex per work-item: for GPUs.
__kernel void map_steps(__global float4* pos, __global float2* walk, __global float4* last,
                        __global int4* state, __global const float4* walkway, float ox,
                        float oy, float oz, float inv_spacing, int nx, int ny, int nz, float iso,
                        float freeze_bound, int count, __global uint* frozen, uint n) {
  const size_t gid = get_global_id(0);
  Walker v;
  if (!walker_load(&v, gid, n, pos, walk, last, state, walkway, ox, oy, oz, inv_spacing, nx, ny, nz))
    return;
  for (int t = 0; t < count; ++t)
    if (!walker_step(&v, walkway, ox, oy, oz, inv_spacing, nx, ny, nz, iso, freeze_bound)) break;
  walker_store(&v, gid, pos, walk, last, state, frozen);
}

// map_steps with two consecutive vertices per work-item, stepped in turn: a CPU runs a
// work-item's steps one after another, each waiting on the last (a square root, divisions, a
// trilinear sample), and a second independent walk gives it work to overlap (TIM 17x17 on PoCL:
// 1.13x pairs/s with two, 1.12x with four, 1.03x with eight). Each vertex's arithmetic is
// map_steps', so the results are the same bit for bit.
__kernel void map_steps_x2(__global float4* pos, __global float2* walk, __global float4* last,
                           __global int4* state, __global const float4* walkway, float ox,
                           float oy, float oz, float inv_spacing, int nx, int ny, int nz, float iso,
                           float freeze_bound, int count, __global uint* frozen, uint n) {
  const size_t first = 2 * get_global_id(0);
  Walker v[2];
  bool moving[2], loaded[2];
  for (int r = 0; r < 2; ++r)
    moving[r] = loaded[r] = walker_load(&v[r], first + r, n, pos, walk, last, state, walkway, ox, oy,
                                        oz, inv_spacing, nx, ny, nz);
  for (int t = 0; t < count && (moving[0] || moving[1]); ++t)
    for (int r = 0; r < 2; ++r)
      if (moving[r])
        moving[r] = walker_step(&v[r], walkway, ox, oy, oz, inv_spacing, nx, ny, nz, iso, freeze_bound);
  for (int r = 0; r < 2; ++r)
    if (loaded[r]) walker_store(&v[r], first + r, pos, walk, last, state, frozen);
}
