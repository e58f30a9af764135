#include "nodes/two_way_gvf.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "nodes/error.hpp"
#include "opencl/gvf.hpp"

namespace surfdiff {

void GvfOptions::validate() const {
  if (iterations < 0)
    throw InputError("--gvf-iterations", "must be ≥ 0, got " + std::to_string(iterations));
  if (!(dt > 0.0f && dt <= 1.0f / 6.0f))
    throw InputError("--gvf-dt", "must be in (0, 1/6] lattice units for a stable diffusion, got " +
                                     std::to_string(dt));
  if (!(tolerance >= 0.0f) || !std::isfinite(tolerance))
    throw InputError("--gvf-tolerance", "must be a finite value ≥ 0, got " + std::to_string(tolerance));
  if (check_every < 1)
    throw InputError("GvfOptions::check_every", "must be ≥ 1, got " + std::to_string(check_every));
}

namespace {

// Two unit normals whose sum is shorter than 1e-6 (|sum|² ≤ kCancel) point opposite ways
// (angle > 179.9999°): their mean has no direction, so F~ = 0 there instead of rounding noise.
constexpr float kCancel = 1e-12f;

struct Float4 {
  float x, y, z, w;
};

// Any of the ≤ 8 cells with node (i, j, k) as a corner active (cells exist for index ≤ n − 2).
bool in_border(const std::vector<std::uint8_t>& active, const Lattice& l, int i, int j, int k) {
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) {
        const int ci = i - di, cj = j - dj, ck = k - dk;
        if (ci < 0 || cj < 0 || ck < 0 || ci > l.nx - 2 || cj > l.ny - 2 || ck > l.nz - 2) continue;
        if (active[l.index(ci, cj, ck)]) return true;
      }
  return false;
}

// ∂V/∂axis at a node, per Å: ScalarField::packed_with_gradient()'s central differences
// (one-sided at the boundary), evaluated only where a border needs it.
float node_derivative(const ScalarField& f, int i, int j, int k, int axis) {
  const Lattice& l = f.lattice;
  const int n = axis == 0 ? l.nx : (axis == 1 ? l.ny : l.nz);
  const int c = axis == 0 ? i : (axis == 1 ? j : k);
  if (n < 2) return 0.0f;
  const int lo = std::max(c - 1, 0), hi = std::min(c + 1, n - 1);
  const float vhi = axis == 0 ? f.at(hi, j, k) : (axis == 1 ? f.at(i, hi, k) : f.at(i, j, hi));
  const float vlo = axis == 0 ? f.at(lo, j, k) : (axis == 1 ? f.at(i, lo, k) : f.at(i, j, lo));
  return (vhi - vlo) / (float(hi - lo) * l.spacing);
}

Vec3 node_gradient(const ScalarField& f, int i, int j, int k) {
  return {node_derivative(f, i, j, k, 0), node_derivative(f, i, j, k, 1), node_derivative(f, i, j, k, 2)};
}

// The serial reference of kernels/gvf.cl: same expressions, same order.
void reference_gvf(const ScalarField& ds, const std::vector<std::uint8_t>& as,
                   const ScalarField& dtg, const std::vector<std::uint8_t>& at,
                   const GvfOptions& o, GvfField& out) {
  const Lattice& l = ds.lattice;
  const std::size_t nodes = l.voxels();
  std::vector<Float4> v(nodes), next(nodes);
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const std::size_t n = l.index(i, j, k);
        const bool bs = in_border(as, l, i, j, k), bt = in_border(at, l, i, j, k);
        Vec3 ns, nt, f;
        if (bs) {
          ns = normalized(node_gradient(ds, i, j, k));
          ++out.border_source;
        }
        if (bt) {
          nt = normalized(node_gradient(dtg, i, j, k));
          ++out.border_target;
        }
        if (bs && bt) {
          const Vec3 m = ns + nt;
          if (m.x * m.x + m.y * m.y + m.z * m.z > kCancel) f = normalized(m);
          ++out.border_both;
        } else if (bs) {
          f = ns;
        } else if (bt) {
          f = nt;
        }
        const float b = (f.x != 0.0f || f.y != 0.0f || f.z != 0.0f) ? 1.0f : 0.0f;
        v[n] = {f.x, f.y, f.z, b};
      }

  const std::size_t sy = std::size_t(l.nx), sz = std::size_t(l.nx) * l.ny;
  const bool early_stop = o.tolerance > 0.0f;
  for (int it = 0; it < o.iterations; ++it) {
    const bool want_residual =
        it + 1 == o.iterations || (early_stop && (it + 1) % o.check_every == 0);
    float residual = 0.0f;
    for (int k = 0; k < l.nz; ++k)
      for (int j = 0; j < l.ny; ++j)
        for (int i = 0; i < l.nx; ++i) {
          const std::size_t n = l.index(i, j, k);
          const Float4 c = v[n];
          if (c.w == 1.0f) {  // border node: v = F~, fixed
            next[n] = c;
            continue;
          }
          const Float4& xm = v[i > 0 ? n - 1 : n];
          const Float4& xp = v[i < l.nx - 1 ? n + 1 : n];
          const Float4& ym = v[j > 0 ? n - sy : n];
          const Float4& yp = v[j < l.ny - 1 ? n + sy : n];
          const Float4& zm = v[k > 0 ? n - sz : n];
          const Float4& zp = v[k < l.nz - 1 ? n + sz : n];
          Float4 r;
          r.x = c.x + o.dt * (xm.x + xp.x + ym.x + yp.x + zm.x + zp.x - 6.0f * c.x);
          r.y = c.y + o.dt * (xm.y + xp.y + ym.y + yp.y + zm.y + zp.y - 6.0f * c.y);
          r.z = c.z + o.dt * (xm.z + xp.z + ym.z + yp.z + zm.z + zp.z - 6.0f * c.z);
          r.w = c.w;
          next[n] = r;
          if (want_residual) {
            const float dx = r.x - c.x, dy = r.y - c.y, dz = r.z - c.z;
            residual = std::max(residual, std::sqrt(dx * dx + dy * dy + dz * dz));
          }
        }
    v.swap(next);
    out.iterations = it + 1;
    if (!want_residual) continue;
    out.residual = residual;
    if (early_stop && residual < o.tolerance) break;
  }
  out.v.resize(4 * nodes);
  for (std::size_t n = 0; n < nodes; ++n) {
    out.v[4 * n + 0] = v[n].x;
    out.v[4 * n + 1] = v[n].y;
    out.v[4 * n + 2] = v[n].z;
    out.v[4 * n + 3] = v[n].w;
  }
}

}  // namespace

Vec3 GvfField::at(int i, int j, int k) const {
  const std::size_t n = 4 * lattice.index(i, j, k);
  return {v[n], v[n + 1], v[n + 2]};
}

Vec3 GvfField::sample(const Vec3& p) const {
  const auto [i, j, k, i1, j1, k1, fx, fy, fz] = lattice.cell_of(p);
  const Vec3 c00 = at(i, j, k) * (1 - fx) + at(i1, j, k) * fx;
  const Vec3 c10 = at(i, j1, k) * (1 - fx) + at(i1, j1, k) * fx;
  const Vec3 c01 = at(i, j, k1) * (1 - fx) + at(i1, j, k1) * fx;
  const Vec3 c11 = at(i, j1, k1) * (1 - fx) + at(i1, j1, k1) * fx;
  return (c00 * (1 - fy) + c10 * fy) * (1 - fz) + (c01 * (1 - fy) + c11 * fy) * fz;
}

namespace {

void check_gvf_inputs(const ScalarField& density_source, const std::vector<std::uint8_t>& active_source,
                      const ScalarField& density_target, const std::vector<std::uint8_t>& active_target,
                      const GvfOptions& options) {
  options.validate();
  const Lattice& l = density_source.lattice;
  if (!(density_target.lattice == l))
    throw std::invalid_argument("two_way_gvf: source and target densities must lie on one pair lattice");
  const std::size_t nodes = l.voxels();
  if (density_source.values.size() != nodes || density_target.values.size() != nodes)
    throw std::invalid_argument("two_way_gvf: a density does not hold one value per lattice node");
  if (active_source.size() != nodes || active_target.size() != nodes)
    throw std::invalid_argument("two_way_gvf: an active-cell mask does not hold one entry per lattice node");
  if (!(l.spacing > 0.0f)) throw std::invalid_argument("two_way_gvf: lattice spacing must be > 0");
}

void set_counters(GvfField& out, const ocl::GvfRun& run) {
  out.iterations = run.iterations;
  out.residual = run.residual;
  out.border_source = run.border_source;
  out.border_target = run.border_target;
  out.border_both = run.border_both;
}

void set_walkways(GvfField& out, ocl::GvfWalkways walkways, const ScalarField& density_source,
                  const ScalarField& density_target) {
  out.walkway_source = std::make_shared<ocl::Buffer>(std::move(walkways.source));
  out.walkway_target = std::make_shared<ocl::Buffer>(std::move(walkways.target));
  out.source_hash = content_hash(density_source.values.data(), density_source.values.size());
  out.target_hash = content_hash(density_target.values.data(), density_target.values.size());
}

}  // namespace

GvfField two_way_gvf(const ScalarField& density_source, const std::vector<std::uint8_t>& active_source,
                     const ScalarField& density_target, const std::vector<std::uint8_t>& active_target,
                     const GvfOptions& options, const ocl::Context* ctx) {
  check_gvf_inputs(density_source, active_source, density_target, active_target, options);
  const Lattice& l = density_source.lattice;
  GvfField out;
  out.lattice = l;
  if (!ctx) {
    reference_gvf(density_source, active_source, density_target, active_target, options, out);
    return out;
  }
  const ocl::GvfGrid grid{l.nx, l.ny, l.nz, l.spacing};
  const ocl::GvfInput in{density_source.values.data(), active_source.data(),
                         density_target.values.data(), active_target.data()};
  const ocl::GvfSchedule schedule{options.iterations, options.dt, options.tolerance,
                                  options.check_every};
  auto field = std::make_shared<ocl::Buffer>();
  ocl::GvfWalkways walkways;
  const ocl::GvfRun run = ocl::gvf_on_device(*ctx, grid, in, schedule, *field, &walkways);
  out.v.assign(l.voxels() * 4, 0.0f);
  ctx->download(*field, out.v);
  out.device = std::move(field);
  set_walkways(out, std::move(walkways), density_source, density_target);
  set_counters(out, run);
  return out;
}

GvfPending::GvfPending() = default;
GvfPending::~GvfPending() = default;

std::unique_ptr<GvfPending> enqueue_two_way_gvf(const ScalarField& density_source,
                                                const std::vector<std::uint8_t>& active_source,
                                                const ScalarField& density_target,
                                                const std::vector<std::uint8_t>& active_target,
                                                const GvfOptions& options, const ocl::Context& ctx,
                                                bool host_copy) {
  check_gvf_inputs(density_source, active_source, density_target, active_target, options);
  const Lattice& l = density_source.lattice;
  auto p = std::make_unique<GvfPending>();
  p->field.lattice = l;
  const ocl::GvfGrid grid{l.nx, l.ny, l.nz, l.spacing};
  const ocl::GvfInput in{density_source.values.data(), active_source.data(),
                         density_target.values.data(), active_target.data()};
  const ocl::GvfSchedule schedule{options.iterations, options.dt, options.tolerance, options.check_every};
  p->commands = ocl::gvf_enqueue(ctx, grid, in, schedule, p->field.v, host_copy, true);
  p->field.source_hash = content_hash(density_source.values.data(), density_source.values.size());
  p->field.target_hash = content_hash(density_target.values.data(), density_target.values.size());
  return p;
}

GvfField finish_two_way_gvf(GvfPending& pending) {
  GvfField out = std::move(pending.field);
  set_counters(out, pending.commands->run());
  if (pending.commands->field.get()) out.device = std::make_shared<ocl::Buffer>(std::move(pending.commands->field));
  out.walkway_source = std::make_shared<ocl::Buffer>(std::move(pending.commands->walkways.source));
  out.walkway_target = std::make_shared<ocl::Buffer>(std::move(pending.commands->walkways.target));
  return out;
}

}  // namespace surfdiff
