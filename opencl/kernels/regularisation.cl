// Mesh regularisation on the level set (SPEC.md §5, paper Eq. 1–3): umbrella Laplacians for
// tension and rigidity, tangential, plus an external force toward ρ = iso.
#pragma OPENCL FP_CONTRACT OFF

// Trilinear sample of a packed (ρ, ∂x ρ, ∂y ρ, ∂z ρ) lattice, clamped to the lattice box.
float4 sample_packed(__global const float4* f, float4 origin, float spacing, int nx, int ny,
                     int nz, float3 p) {
  float3 u = (p - origin.xyz) / spacing;
  u = clamp(u, (float3)(0.0f), (float3)((float)(nx - 1), (float)(ny - 1), (float)(nz - 1)));
  const int i = min((int)u.x, nx - 2), j = min((int)u.y, ny - 2), k = min((int)u.z, nz - 2);
  const float fx = u.x - (float)i, fy = u.y - (float)j, fz = u.z - (float)k;
  const int n = i + nx * (j + ny * k), sy = nx, sz = nx * ny;
  const float4 c00 = f[n] + (f[n + 1] - f[n]) * fx;
  const float4 c10 = f[n + sy] + (f[n + sy + 1] - f[n + sy]) * fx;
  const float4 c01 = f[n + sz] + (f[n + sz + 1] - f[n + sz]) * fx;
  const float4 c11 = f[n + sz + sy] + (f[n + sz + sy + 1] - f[n + sz + sy]) * fx;
  const float4 c0 = c00 + (c10 - c00) * fy;
  const float4 c1 = c01 + (c11 - c01) * fy;
  return c0 + (c1 - c0) * fz;
}

// lap[v] = mean of v's neighbours − v (the umbrella operator).
__kernel void umbrella(__global const float4* pos, __global const int* nb_start,
                       __global const int* nb, __global float4* lap, int n) {
  const int v = get_global_id(0);
  if (v >= n) return;
  const int first = nb_start[v], last = nb_start[v + 1];
  float4 sum = (float4)(0.0f);
  for (int a = first; a < last; ++a) sum += pos[nb[a]];
  const int count = last - first;
  lap[v] = count > 0 ? sum / (float)count - pos[v] : (float4)(0.0f);
  lap[v].w = 0.0f;
}

// One step s ← s + σ((1 − μ) F_int + μ F_ext). F_int = τ·L − ρ·L², projected on the tangent
// plane; F_ext moves along the outward normal toward ρ = iso by min(step, |first-order
// distance|); a vertex whose side of the iso-surface changes halves its step; a vertex whose
// displacement falls below freeze_len stops.
__kernel void regularise_step(__global const float4* pos, __global const float4* lap,
                              __global const int* nb_start, __global const int* nb,
                              __global const float4* density, float4 origin, float spacing,
                              int nx, int ny, int nz, __global float* step, __global int* side,
                              __global int* frozen, __global float4* pos_out, float tension,
                              float rigidity, float force_scale, float external_weight,
                              float iso, float freeze_len, int n) {
  const int v = get_global_id(0);
  if (v >= n) return;
  const float4 p = pos[v];
  if (frozen[v]) {
    pos_out[v] = p;
    return;
  }
  const int first = nb_start[v], last = nb_start[v + 1];
  float4 sum = (float4)(0.0f);
  for (int a = first; a < last; ++a) sum += lap[nb[a]];
  const int count = last - first;
  const float4 lap2 = count > 0 ? sum / (float)count - lap[v] : (float4)(0.0f);
  float3 f_int = tension * lap[v].xyz - rigidity * lap2.xyz;

  const float4 s = sample_packed(density, origin, spacing, nx, ny, nz, p.xyz);
  const float glen = sqrt(s.y * s.y + s.z * s.z + s.w * s.w);
  float3 f_ext = (float3)(0.0f);
  if (glen > 1e-12f) {
    const float3 outward = -s.yzw / glen;
    f_int -= dot(f_int, outward) * outward;
    const float d = (s.x - iso) / glen;  // > 0 inside: move outward
    const int sgn = d > 0.0f ? 1 : -1;
    if (side[v] != 0 && side[v] != sgn) step[v] *= 0.5f;
    side[v] = sgn;
    f_ext = (float)sgn * fmin(step[v], fabs(d)) * outward;
  }
  const float3 disp = force_scale * ((1.0f - external_weight) * f_int + external_weight * f_ext);
  pos_out[v] = (float4)(p.xyz + disp, 0.0f);
  if (sqrt(dot(disp, disp)) < freeze_len) frozen[v] = 1;
}

// Newton steps onto ρ = iso along the gradient, each at most max_move long: the last phase of
// the regularisation, so the tangential smoothing leaves no vertex off the level set. A vertex
// stops after a step shorter than stop_move (Newton converges quadratically: the next step
// would be far shorter still), which ends most vertices after 2–4 of the `steps`.
__kernel void project_to_level_set(__global float4* pos, __global const float4* density,
                                   float4 origin, float spacing, int nx, int ny, int nz,
                                   float iso, float max_move, float stop_move, int steps, int n) {
  const int v = get_global_id(0);
  if (v >= n) return;
  float3 p = pos[v].xyz;
  for (int s = 0; s < steps; ++s) {
    const float4 f = sample_packed(density, origin, spacing, nx, ny, nz, p);
    const float g2 = f.y * f.y + f.z * f.z + f.w * f.w;
    if (g2 < 1e-24f) break;
    float3 move = -(f.x - iso) / g2 * f.yzw;
    const float len = sqrt(dot(move, move));
    if (len > max_move) move *= max_move / len;
    p += move;
    if (len < stop_move) break;
  }
  pos[v] = (float4)(p, 0.0f);
}
