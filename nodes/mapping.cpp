#include "nodes/mapping.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "nodes/error.hpp"
#include "opencl/context.hpp"
#include "opencl/mapping.hpp"

namespace surfdiff {

void MappingOptions::validate() const {
  if (!(initial_step > 0.0f) || !std::isfinite(initial_step))
    throw InputError("--map-step", "must be a finite value > 0 (× Δ), got " + std::to_string(initial_step));
  if (!(freeze_step > 0.0f && freeze_step <= initial_step))
    throw InputError("--map-freeze-step", "must be in (0, --map-step] (× Δ), got " +
                                              std::to_string(freeze_step));
  if (max_iterations < 0)
    throw InputError("--map-iterations", "must be ≥ 0, got " + std::to_string(max_iterations));
  if (check_every < 1)
    throw InputError("MappingOptions::check_every", "must be ≥ 1, got " + std::to_string(check_every));
  if (!std::isfinite(iso)) throw InputError("--iso", "must be finite");
  if (!(reach_max >= 0.0f)) throw InputError("MappingOptions::reach_max", "must be ≥ 0 (or infinity)");
}

// Non-negative floats order as their bits do, as signed integers (a negative value, −0 or a NaN
// with the sign bit has a negative one): integer reductions, which vectorise, where float ones
// (NaN rules) do not.
float density_bound(const std::vector<float>& values) {
  std::int32_t lo = 0, hi = 0;
  for (const float x : values) {
    std::int32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    lo = std::min(lo, bits), hi = std::max(hi, bits);
  }
  constexpr std::int32_t kInfinityBits = 0x7f800000;
  if (lo < 0 || hi >= kInfinityBits) return std::numeric_limits<float>::infinity();
  float max;
  std::memcpy(&max, &hi, sizeof max);
  return max;
}

namespace {

enum Status { kMoving = 0, kFrozen = 1, kStalled = 2, kTrapped = 3, kOutside = 4 };

// (vx, vy, vz, ρ_reach) per node: the layout kernels/mapping.cl walks on.
std::vector<float> pack_walkway(const GvfField& field, const ScalarField& reach) {
  const std::size_t nodes = reach.values.size();
  if (field.v.size() != 4 * nodes)
    throw std::invalid_argument(
        "deform_onto: the GVF field has no host copy (enqueue_two_way_gvf without one), so it can only be walked "
        "on a device that shares its buffer's OpenCL context");
  std::vector<float> w(4 * nodes);
  for (std::size_t n = 0; n < nodes; ++n) {
    w[4 * n + 0] = field.v[4 * n + 0];
    w[4 * n + 1] = field.v[4 * n + 1];
    w[4 * n + 2] = field.v[4 * n + 2];
    w[4 * n + 3] = reach.values[n];
  }
  return w;
}

// The device walkways of the last fields this thread mapped on: a pair maps S onto T and
// backtracks refined vertices with the same field several times, so the walkway is built once
// per (field, reach density, context) instead of once per call. A field computed on this
// context's device is packed there (no host round trip) and recognised by its buffer; any other
// is packed on the host, uploaded, and recognised by the content hash of its values (not by
// address, so a new field is never mistaken for an old one that lived at the same address).
// The reach density is always recognised by its content hash. Any queue of the same OpenCL
// context may use the buffers.
struct WalkwayCache {
  struct Entry {
    cl_context context = nullptr;  // the buffer holds a reference: the handle stays unique
    std::weak_ptr<const ocl::Buffer> device_field;  // expired: no match
    std::uint64_t field_hash = 0, reach_hash = 0;
    std::size_t nodes = 0;
    ocl::Buffer buffer;
  };
  Entry entries[2];
  int next = 0;

  static bool on_context(const ocl::Buffer& b, const ocl::Context& ctx) { return ctx.shares(b); }

  // The field's own walkway for this reach density (its S's or T's, by content hash), when the
  // GVF left them on ctx's context; null otherwise.
  static const ocl::Buffer* own_walkway(const ocl::Context& ctx, const GvfField& field, const ScalarField& reach,
                                        std::uint64_t reach_hash) {
    if (!field.walkway_target || !field.walkway_source || !on_context(*field.walkway_target, ctx)) return nullptr;
    if (reach.values.size() != field.lattice.voxels()) return nullptr;
    if (reach_hash == field.target_hash) return field.walkway_target.get();
    if (reach_hash == field.source_hash) return field.walkway_source.get();
    return nullptr;
  }

  const ocl::Buffer& get(const ocl::Context& ctx, const GvfField& field, const ScalarField& reach) {
    const std::uint64_t rh = content_hash(reach.values.data(), reach.values.size());
    if (const ocl::Buffer* own = own_walkway(ctx, field, reach, rh)) return *own;
    const bool on_device = field.device && on_context(*field.device, ctx);
    const std::uint64_t fh = on_device ? 0 : content_hash(field.v.data(), field.v.size());
    for (Entry& e : entries) {
      if (e.context != ctx.context() || e.reach_hash != rh || e.nodes != reach.values.size()) continue;
      if (on_device ? e.device_field.lock() == field.device : (e.device_field.expired() && e.field_hash == fh))
        return e.buffer;
    }
    Entry& e = entries[next];
    next = 1 - next;
    e.context = ctx.context();
    e.field_hash = fh;
    e.reach_hash = rh;
    e.nodes = reach.values.size();
    if (on_device) {
      e.device_field = field.device;
      const Lattice& l = reach.lattice;
      const ocl::MapGrid grid{l.origin.x, l.origin.y, l.origin.z, l.spacing, l.nx, l.ny, l.nz};
      const ocl::Buffer reach_buffer = ctx.upload(reach.values, CL_MEM_READ_ONLY);
      e.buffer = ocl::walkway(ctx, grid, *field.device, reach_buffer);
    } else {
      e.device_field.reset();
      e.buffer = ctx.upload(pack_walkway(field, reach), CL_MEM_READ_ONLY);
    }
    return e.buffer;
  }
};

struct Sample {
  float x, y, z, w;  // v and ρ
};

// The serial reference of kernels/mapping.cl: same expressions in the same order, so both
// paths take the same crossing decisions up to float rounding of sqrt and division.
class Walker {
public:
  Walker(const std::vector<float>& walkway, const Lattice& l, const MappingOptions& o)
      : f_(walkway), l_(l), inv_(1.0f / l.spacing), iso_(o.iso), step0_(o.initial_step * l.spacing),
        freeze_(o.freeze_step * l.spacing), max_steps_(o.max_iterations) {}

  // Walks one point; returns its status.
  int walk(Vec3& p, float& g, int& steps, int& crossings) const {
    float ux = (p.x - l_.origin.x) * inv_, uy = (p.y - l_.origin.y) * inv_,
          uz = (p.z - l_.origin.z) * inv_;
    const float rho0 = sample(ux, uy, uz).w;
    const Vec3 grad = gradient(ux, uy, uz);
    const float gn = std::sqrt(grad.x * grad.x + grad.y * grad.y + grad.z * grad.z);
    g = 0.0f;
    steps = 0;
    crossings = 0;
    if (std::fabs(rho0 - iso_) < freeze_ * gn) return kFrozen;
    float step = step0_, sign = rho0 > iso_ ? -1.0f : 1.0f;
    Vec3 last;  // unit direction of the last move when it did not cross
    bool last_valid = false;
    const float top_x = float(l_.nx - 1), top_y = float(l_.ny - 1), top_z = float(l_.nz - 1);
    Sample q = sample(ux, uy, uz);
    while (steps < max_steps_) {
      const float len = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
      if (!(len > 1e-20f)) return kStalled;
      const float dx = (q.x / len) * sign, dy = (q.y / len) * sign, dz = (q.z / len) * sign;
      if (last_valid && dx * last.x + dy * last.y + dz * last.z < 0.0f) return kTrapped;
      p.x = p.x + dx * step;
      p.y = p.y + dy * step;
      p.z = p.z + dz * step;
      g = g + ((crossings & 1) ? -step : step);
      ++steps;
      ux = (p.x - l_.origin.x) * inv_;
      uy = (p.y - l_.origin.y) * inv_;
      uz = (p.z - l_.origin.z) * inv_;
      if (!(ux >= 0.0f && uy >= 0.0f && uz >= 0.0f && ux <= top_x && uy <= top_y && uz <= top_z))
        return kOutside;
      q = sample(ux, uy, uz);
      if ((q.w > iso_) != (sign < 0.0f)) {
        sign = -sign;
        step = step * 0.5f;
        ++crossings;
        last_valid = false;
        if (step < freeze_) return kFrozen;
      } else {
        last = Vec3(dx, dy, dz);
        last_valid = true;
      }
    }
    return kMoving;
  }

private:
  static void locate(float u, int n, int& i, float& f) {
    if (n < 2) {
      i = 0;
      f = 0.0f;
      return;
    }
    u = std::fmin(std::fmax(u, 0.0f), float(n - 1));
    i = std::min(static_cast<int>(u), n - 2);
    f = u - float(i);
  }
  const float* at(int i, int j, int k) const { return &f_[4 * l_.index(i, j, k)]; }

  Sample sample(float ux, float uy, float uz) const {
    int i, j, k;
    float fx, fy, fz;
    locate(ux, l_.nx, i, fx);
    locate(uy, l_.ny, j, fy);
    locate(uz, l_.nz, k, fz);
    const int i1 = std::min(i + 1, l_.nx - 1), j1 = std::min(j + 1, l_.ny - 1),
              k1 = std::min(k + 1, l_.nz - 1);
    const float *a = at(i, j, k), *b = at(i1, j, k), *c = at(i, j1, k), *d = at(i1, j1, k),
                *e = at(i, j, k1), *f = at(i1, j, k1), *g = at(i, j1, k1), *h = at(i1, j1, k1);
    float out[4];
    for (int ch = 0; ch < 4; ++ch) {
      const float c00 = a[ch] * (1.0f - fx) + b[ch] * fx;
      const float c10 = c[ch] * (1.0f - fx) + d[ch] * fx;
      const float c01 = e[ch] * (1.0f - fx) + f[ch] * fx;
      const float c11 = g[ch] * (1.0f - fx) + h[ch] * fx;
      const float c0 = c00 * (1.0f - fy) + c10 * fy;
      const float c1 = c01 * (1.0f - fy) + c11 * fy;
      out[ch] = c0 * (1.0f - fz) + c1 * fz;
    }
    return {out[0], out[1], out[2], out[3]};
  }

  float derivative(int i, int j, int k, int axis) const {
    const int n = axis == 0 ? l_.nx : (axis == 1 ? l_.ny : l_.nz);
    const int c = axis == 0 ? i : (axis == 1 ? j : k);
    if (n < 2) return 0.0f;
    const int lo = std::max(c - 1, 0), hi = std::min(c + 1, n - 1);
    float vhi, vlo;
    if (axis == 0) {
      vhi = at(hi, j, k)[3];
      vlo = at(lo, j, k)[3];
    } else if (axis == 1) {
      vhi = at(i, hi, k)[3];
      vlo = at(i, lo, k)[3];
    } else {
      vhi = at(i, j, hi)[3];
      vlo = at(i, j, lo)[3];
    }
    return (vhi - vlo) / (float(hi - lo) * l_.spacing);
  }

  Vec3 gradient(float ux, float uy, float uz) const {
    int i, j, k;
    float fx, fy, fz;
    locate(ux, l_.nx, i, fx);
    locate(uy, l_.ny, j, fy);
    locate(uz, l_.nz, k, fz);
    Vec3 g;
    for (int c = 0; c < 8; ++c) {
      const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
      const int ii = std::min(i + di, l_.nx - 1), jj = std::min(j + dj, l_.ny - 1),
                kk = std::min(k + dk, l_.nz - 1);
      const float w = (di ? fx : 1.0f - fx) * (dj ? fy : 1.0f - fy) * (dk ? fz : 1.0f - fz);
      g.x = g.x + derivative(ii, jj, kk, 0) * w;
      g.y = g.y + derivative(ii, jj, kk, 1) * w;
      g.z = g.z + derivative(ii, jj, kk, 2) * w;
    }
    return g;
  }

  const std::vector<float>& f_;
  const Lattice& l_;
  float inv_, iso_, step0_, freeze_;
  int max_steps_;
};

}  // namespace

namespace {

void check_walk_inputs(const std::vector<Vec3>& start, const GvfField& field, const ScalarField& reach_density,
                       const MappingOptions& options) {
  options.validate();
  const Lattice& l = reach_density.lattice;
  if (!(field.lattice == l))
    throw std::invalid_argument("deform_onto: the GVF field and the reach density must share one lattice");
  const bool device_only = field.v.empty() && (field.device || field.walkway_target);  // no host copy
  if ((!device_only && field.v.size() != 4 * l.voxels()) || reach_density.values.size() != l.voxels())
    throw std::invalid_argument("deform_onto: field or density size does not match its lattice");
  if (!(l.spacing > 0.0f)) throw std::invalid_argument("deform_onto: lattice spacing must be > 0");
  for (std::size_t v = 0; v < start.size(); ++v)
    if (!std::isfinite(start[v].x) || !std::isfinite(start[v].y) || !std::isfinite(start[v].z))
      throw std::invalid_argument("deform_onto: start point " + std::to_string(v) + " is not finite");
}

// Each path's end state as VertexPaths counts it.
void count_ends(VertexPaths& out, const std::vector<int>& status) {
  const std::size_t n = status.size();
  out.end.resize(n);
  out.converged.assign(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    out.end[v] = static_cast<PathEnd>(status[v]);
    out.converged[v] = status[v] == kFrozen ? 1 : 0;
    out.stalled += status[v] == kStalled;
    out.trapped += status[v] == kTrapped;
    out.left_lattice += status[v] == kOutside;
    out.unconverged += !out.converged[v];
    out.iterations = std::max(out.iterations, out.steps[v]);
  }
}

}  // namespace

DeviceWalk device_walk(const std::vector<Vec3>& start, const GvfField& field, const ScalarField& reach_density,
                       const MappingOptions& options) {
  check_walk_inputs(start, field, reach_density, options);
  const Lattice& l = reach_density.lattice;
  DeviceWalk w;
  w.grid = ocl::MapGrid{l.origin.x, l.origin.y, l.origin.z, l.spacing, l.nx, l.ny, l.nz};
  w.grid.reach_max = options.reach_max;
  w.schedule = ocl::MapSchedule{options.initial_step * l.spacing, options.freeze_step * l.spacing,
                                options.max_iterations, options.check_every, options.iso};
  w.xyz.resize(3 * start.size());
  for (std::size_t v = 0; v < start.size(); ++v)
    for (int a = 0; a < 3; ++a) w.xyz[3 * v + a] = start[v][a];
  return w;
}

ocl::Buffer device_walkway(const ocl::Context& ctx, const GvfField& field, const ScalarField& reach_density) {
  if (field.device && WalkwayCache::on_context(*field.device, ctx)) {
    const Lattice& l = reach_density.lattice;
    const ocl::MapGrid grid{l.origin.x, l.origin.y, l.origin.z, l.spacing, l.nx, l.ny, l.nz};
    return ocl::walkway_enqueued(ctx, grid, *field.device, reach_density.values);
  }
  return ocl::walkway_copied(ctx, pack_walkway(field, reach_density));
}

VertexPaths paths_from_run(const std::vector<Vec3>& start, const ocl::MapRun& run) {
  const std::size_t n = start.size();
  VertexPaths out;
  out.position.resize(n);
  out.g.resize(n);
  out.steps.resize(n);
  out.crossings.resize(n);
  for (std::size_t v = 0; v < n; ++v) {
    out.position[v] = Vec3(run.pos_g[4 * v], run.pos_g[4 * v + 1], run.pos_g[4 * v + 2]);
    out.g[v] = run.pos_g[4 * v + 3];
    out.steps[v] = run.steps[v];
    out.crossings[v] = run.crossings[v];
  }
  count_ends(out, run.status);
  return out;
}

VertexPaths deform_onto(const std::vector<Vec3>& start, const GvfField& field,
                        const ScalarField& reach_density, const MappingOptions& options,
                        const ocl::Context* ctx) {
  if (ctx) {
    const DeviceWalk w = device_walk(start, field, reach_density, options);
    thread_local WalkwayCache cache;
    return paths_from_run(start, ocl::deform_on_device(*ctx, w.grid, cache.get(*ctx, field, reach_density), w.xyz,
                                                       w.schedule));
  }
  check_walk_inputs(start, field, reach_density, options);
  const std::size_t n = start.size();
  VertexPaths out;
  out.position = start;
  out.g.assign(n, 0.0f);
  out.steps.assign(n, 0);
  out.crossings.assign(n, 0);
  std::vector<int> status(n, kMoving);
  const std::vector<float> walkway = pack_walkway(field, reach_density);
  const Walker walker(walkway, reach_density.lattice, options);
  for (std::size_t v = 0; v < n; ++v)
    status[v] = walker.walk(out.position[v], out.g[v], out.steps[v], out.crossings[v]);
  count_ends(out, status);
  return out;
}

}  // namespace surfdiff
