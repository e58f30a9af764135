#include "nodes/gaussian_density.hpp"

#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

#include "nodes/error.hpp"
#include "nodes/vdb_density.hpp"
#include "opencl/blocking_waits.hpp"
#include "opencl/context.hpp"
#include "opencl/error.hpp"

namespace surfdiff {

// The density kernel's buffers, made with copies of the bins (no blocking write).
struct DensityPending::Commands {
  ocl::Buffer rho, atoms, start, list;
};

void DensityOptions::validate() const {
  auto positive = [](float v, const char* opt) {
    if (!(v > 0) || !std::isfinite(v))
      throw InputError(opt, "must be a positive number (got " + std::to_string(v) + ")");
  };
  positive(spacing, "--spacing");
  positive(iso, "--iso");
  positive(radius_scale, "--radius-scale");
  positive(cutoff_sigma, "--cutoff");
  if (!(iso < 1.0f))
    throw InputError("--iso", "must be below 1 (each atom's density peaks at 1; got " +
                                  std::to_string(iso) + ")");
  if (!(padding_voxels >= 1) || !std::isfinite(padding_voxels))
    throw InputError("--padding", "must be at least 1 voxel");
  // The surface of one atom lies at σ·sqrt(2 ln(1/iso)); a cut-off inside it would cut the
  // surface itself.
  if (cutoff_sigma * cutoff_sigma < 2.0f * std::log(1.0f / iso))
    throw InputError("--cutoff", "is inside the iso-surface of a single atom (need cutoff > " +
                                     std::to_string(std::sqrt(2.0f * std::log(1.0f / iso))) + ")");
}

std::vector<DensityAtom> density_atoms(const Structure& s, const DensityOptions& o) {
  std::vector<DensityAtom> out;
  out.reserve(s.atoms.size());
  for (const Atom& a : s.atoms) {
    if (a.hydrogen && !o.include_hydrogens) continue;
    const float r = a.radius > 0 ? a.radius : vdw_radius(a.element);
    out.push_back({a.position, r * o.radius_scale});
  }
  if (out.empty())
    throw InputError(s.path, "no atoms left for the surface (hydrogens are excluded unless "
                             "--hydrogens is given)");
  return out;
}

Lattice density_lattice(const std::vector<DensityAtom>& atoms, const DensityOptions& o) {
  o.validate();
  Vec3 lo(std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
          std::numeric_limits<float>::max());
  Vec3 hi = -lo;
  float max_sigma = 0;
  for (const DensityAtom& a : atoms) {
    lo = min(lo, a.position);
    hi = max(hi, a.position);
    max_sigma = std::max(max_sigma, a.sigma);
  }
  const float pad = max_sigma + o.padding_voxels * o.spacing;
  // Count the voxels in double first: far-apart or huge coordinates must be refused before
  // any index arithmetic or allocation.
  double voxels = 1;
  int dims[3];
  for (int a = 0; a < 3; ++a) {
    const double n = std::ceil((double(hi[a]) + pad) / o.spacing) - std::floor((double(lo[a]) - pad) / o.spacing) + 1;
    voxels *= n;
    dims[a] = n < 2e9 ? int(n) : -1;
  }
  if (!(voxels <= double(o.max_voxels)))
    throw InputError("--max-voxels",
                     "the lattice would have " + std::to_string(std::llround(std::min(voxels, 9e18))) + " voxels (" +
                         (dims[0] > 0 ? std::to_string(dims[0]) : std::string("huge")) + "x" +
                         (dims[1] > 0 ? std::to_string(dims[1]) : std::string("huge")) + "x" +
                         (dims[2] > 0 ? std::to_string(dims[2]) : std::string("huge")) + ", about " +
                         std::to_string(std::llround(std::min(voxels, 9e18) * 4 / 1e6)) +
                         " MB per float field; a pair holds about 12 such fields), more than the budget of " +
                         std::to_string(o.max_voxels) + "; raise --max-voxels or use a coarser --spacing");
  const Lattice l = Lattice::covering(lo, hi, o.spacing, pad);
  return l;
}

Lattice union_lattice(const Lattice& a, const Lattice& b) {
  const float h = a.spacing;
  const Vec3 a_hi = a.node(a.nx - 1, a.ny - 1, a.nz - 1), b_hi = b.node(b.nx - 1, b.ny - 1, b.nz - 1);
  return Lattice::covering(min(a.origin, b.origin), max(a_hi, b_hi), h, 0.0f);
}

namespace {

// The lattice cut into bricks of kBrick nodes (the kernel's work-groups); per brick, the atoms
// whose cut-off sphere reaches the brick's box, in atom order. Every node of a brick loops over
// the same list, so the loop is uniform across the work-group and PoCL runs it vectorised across
// the nodes; the lists hold ≈3× the atoms that contribute (the box grown by the cut-off),
// against ≈6× for the 27 cut-off-sized bins around each node that this replaced.
constexpr int kBrick[3] = {16, 4, 2};  // x: the kernel's float16 rows

struct AtomBricks {
  std::vector<float> atoms;  // 4 floats an atom: x, y, z, 1/(2σ²), in input order
  std::vector<int> start;    // bricks + 1
  std::vector<int> list;     // atom indices, brick after brick
  int bnx = 0, bny = 0, bnz = 0;
};

AtomBricks brick_atoms(const std::vector<DensityAtom>& atoms, const Lattice& l, float cutoff_sigma) {
  AtomBricks b;
  b.bnx = (l.nx + kBrick[0] - 1) / kBrick[0];
  b.bny = (l.ny + kBrick[1] - 1) / kBrick[1];
  b.bnz = (l.nz + kBrick[2] - 1) / kBrick[2];
  const std::size_t bricks = std::size_t(b.bnx) * b.bny * b.bnz;
  b.atoms.resize(4 * atoms.size());
  const float h = l.spacing;
  const float edge[3] = {kBrick[0] * h, kBrick[1] * h, kBrick[2] * h};
  const int bn[3] = {b.bnx, b.bny, b.bnz};
  // Pass 0 counts, pass 1 fills; both visit (atom, brick) in the same order.
  std::vector<int> count(bricks + 1, 0), fill;
  std::vector<float> axis_d2[3];  // per axis, the squared distances of the atom to each brick's node range
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t a = 0; a < atoms.size(); ++a) {
      const DensityAtom& at = atoms[a];
      const float reach = cutoff_sigma * at.sigma;
      const Vec3 u = at.position - l.origin;
      const float c[3] = {u.x, u.y, u.z};
      // Bricks whose node box [lo, lo + (kBrick − 1)·h] can lie within `reach` of the atom.
      int lo[3], hi[3];
      for (int ax = 0; ax < 3; ++ax) {
        lo[ax] = std::clamp(int(std::floor((c[ax] - reach) / edge[ax])) - 1, 0, bn[ax] - 1);
        hi[ax] = std::clamp(int(std::floor((c[ax] + reach) / edge[ax])) + 1, 0, bn[ax] - 1);
        axis_d2[ax].resize(std::size_t(hi[ax] - lo[ax] + 1));
        for (int t = lo[ax]; t <= hi[ax]; ++t) {
          const float box_lo = float(t * kBrick[ax]) * h;
          const float box_hi = float(t * kBrick[ax] + kBrick[ax] - 1) * h;
          const float d = c[ax] < box_lo ? box_lo - c[ax] : (c[ax] > box_hi ? c[ax] - box_hi : 0.0f);
          axis_d2[ax][std::size_t(t - lo[ax])] = d * d;
        }
      }
      // A margin of one spacing covers rounding in the node positions.
      const float within2 = (reach + h) * (reach + h);
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y) {
          const float dy2 = axis_d2[1][std::size_t(y - lo[1])], dz2 = axis_d2[2][std::size_t(z - lo[2])];
          const std::size_t row = std::size_t(b.bnx) * (std::size_t(y) + std::size_t(b.bny) * z);
          for (int x = lo[0]; x <= hi[0]; ++x) {
            // The squared distance from the atom to the brick's node box, summed x, y, z.
            if ((axis_d2[0][std::size_t(x - lo[0])] + dy2) + dz2 > within2) continue;
            const std::size_t brick = std::size_t(x) + row;
            if (pass == 0) ++count[brick + 1];
            else b.list[std::size_t(fill[brick]++)] = int(a);
          }
        }
    }
    if (pass == 0) {
      for (std::size_t i = 1; i <= bricks; ++i) count[i] += count[i - 1];
      b.start = count;
      fill.assign(count.begin(), count.end() - 1);
      b.list.resize(std::size_t(count[bricks]));
    }
  }
  for (std::size_t a = 0; a < atoms.size(); ++a) {
    const DensityAtom& at = atoms[a];
    b.atoms[4 * a + 0] = at.position.x;
    b.atoms[4 * a + 1] = at.position.y;
    b.atoms[4 * a + 2] = at.position.z;
    b.atoms[4 * a + 3] = 1.0f / (2.0f * at.sigma * at.sigma);
  }
  return b;
}

// The serial reference: the same gather, in the same order, as the kernel.
void gather_serial(const AtomBricks& b, const Lattice& l, float half_cut2, std::vector<float>& rho) {
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const Vec3 p = l.origin + Vec3(float(i), float(j), float(k)) * l.spacing;
        const std::size_t brick = std::size_t(i / kBrick[0]) +
                                  std::size_t(b.bnx) * (std::size_t(j / kBrick[1]) + std::size_t(b.bny) * std::size_t(k / kBrick[2]));
        float sum = 0;
        for (int a = b.start[brick]; a < b.start[brick + 1]; ++a) {
          const float* at = &b.atoms[4 * std::size_t(b.list[std::size_t(a)])];
          const float dx = p.x - at[0], dy = p.y - at[1], dz = p.z - at[2];
          const float e = (dx * dx + dy * dy + dz * dz) * at[3];
          if (e < half_cut2) sum += std::exp(-e);
        }
        rho[l.index(i, j, k)] = sum;
      }
}

// Enqueues the gather into rho (read back without blocking); returns the read's event.
cl_event enqueue_gather(const AtomBricks& b, const Lattice& l, float half_cut2, std::vector<float>& rho,
                        const ocl::Context& ctx, DensityPending::Commands& c) {
  auto copy = [&ctx](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    const T none{};  // an empty list still gets a buffer
    return v.empty() ? ctx.copy_of(&none, sizeof none, CL_MEM_READ_ONLY)
                     : ctx.copy_of(v.data(), v.size() * sizeof(T), CL_MEM_READ_ONLY);
  };
  c.rho = ctx.buffer(rho.size() * sizeof(float), CL_MEM_WRITE_ONLY);
  c.atoms = copy(b.atoms), c.start = copy(b.start), c.list = copy(b.list);
  ocl::Kernel k = ctx.kernel("gaussian_density.cl", "gaussian_density");
  const cl_float4 origin = {{l.origin.x, l.origin.y, l.origin.z, 0.0f}};
  k.args(c.rho, cl_int(l.nx), cl_int(l.ny), cl_int(l.nz), origin, cl_float(l.spacing), c.atoms,
         c.start, c.list, cl_int(b.bnx), cl_int(b.bny), cl_float(half_cut2));
  // One work-item per row of 16 nodes; a work-group is one brick.
  const std::size_t n[3] = {std::size_t(b.bnx), std::size_t(l.ny), std::size_t(l.nz)};
  const std::size_t local[3] = {1, std::size_t(kBrick[1]), std::size_t(kBrick[2])};
  ctx.launch3d(k, n, local);
  cl_event e = nullptr;
  ocl::check(clEnqueueReadBuffer(ctx.queue(), c.rho.get(), CL_FALSE, 0, rho.size() * sizeof(float), rho.data(), 0,
                                 nullptr, &e),
             "clEnqueueReadBuffer(density)");
  ocl::check(clFlush(ctx.queue()), "clFlush");
  return e;
}

void check_budget(const Lattice& lattice, const DensityOptions& o) {
  o.validate();
  if (lattice.voxels() > o.max_voxels)
    throw InputError("--max-voxels", "the lattice has " + std::to_string(lattice.voxels()) + " voxels (about " +
                                         std::to_string(lattice.voxels() * 4 / 1000000) +
                                         " MB per float field), more than the budget of " +
                                         std::to_string(o.max_voxels) + "; raise --max-voxels");
}

}  // namespace

DensityPending::DensityPending() = default;
DensityPending::~DensityPending() {
  if (done) clReleaseEvent(done);
}

std::unique_ptr<DensityPending> enqueue_gaussian_density(const std::vector<DensityAtom>& atoms,
                                                         const Lattice& lattice, const DensityOptions& o,
                                                         const ocl::Context& ctx) {
  check_budget(lattice, o);
  auto p = std::make_unique<DensityPending>();
  p->density.field.lattice = lattice;
  p->density.field.values.assign(lattice.voxels(), 0.0f);
  p->commands = std::make_unique<DensityPending::Commands>();
  const AtomBricks bins = brick_atoms(atoms, lattice, o.cutoff_sigma);
  p->done = enqueue_gather(bins, lattice, 0.5f * o.cutoff_sigma * o.cutoff_sigma, p->density.field.values, ctx,
                           *p->commands);
  return p;
}

Density finish_gaussian_density(DensityPending& pending) {
  pending.commands.reset();
  return std::move(pending.density);
}

Density gaussian_density(const std::vector<DensityAtom>& atoms, const Lattice& lattice,
                         const DensityOptions& o, const ocl::Context* ctx) {
  if (ctx) {
    std::unique_ptr<DensityPending> p = enqueue_gaussian_density(atoms, lattice, o, *ctx);
    ocl::note_blocking_wait();
    ocl::check(clWaitForEvents(1, &p->done), "clWaitForEvents(density)");
    return finish_gaussian_density(*p);
  }
  check_budget(lattice, o);
  Density d;
  d.field.lattice = lattice;
  d.field.values.assign(lattice.voxels(), 0.0f);
  gather_serial(brick_atoms(atoms, lattice, o.cutoff_sigma), lattice, 0.5f * o.cutoff_sigma * o.cutoff_sigma,
                d.field.values);
  return d;
}

SparseDensity sparse_density(const Density& d) {
  const Lattice& lattice = d.field.lattice;
  openvdb::initialize();
  auto vdb = std::make_shared<VdbDensity>();
  vdb->grid = openvdb::FloatGrid::create(0.0f);
  vdb->grid->setName("density");
  vdb->grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(lattice.spacing);
  xf->postTranslate(openvdb::Vec3d(lattice.origin.x, lattice.origin.y, lattice.origin.z));
  vdb->grid->setTransform(xf);
  const openvdb::CoordBBox box(openvdb::Coord(0, 0, 0),
                               openvdb::Coord(lattice.nx - 1, lattice.ny - 1, lattice.nz - 1));
  // Our values are x fastest: OpenVDB's LayoutXYZ.
  openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(box, d.field.values.data());
  openvdb::tools::copyFromDense(dense, *vdb->grid, 0.0f);
  SparseDensity s;
  s.active_voxels = vdb->grid->activeVoxelCount();
  s.grid = std::move(vdb);
  return s;
}

void write_vdb(const SparseDensity& d, const std::string& path) {
  if (!d.grid) throw InputError(path, "no density grid to write");
  openvdb::io::File file(path);
  openvdb::GridPtrVec grids{d.grid->grid};
  file.write(grids);
  file.close();
}

}  // namespace surfdiff
