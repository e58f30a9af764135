#include "nodes/gaussian_density.hpp"

#include <openvdb/tools/Dense.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "nodes/error.hpp"
#include "nodes/vdb_density.hpp"
#include "opencl/context.hpp"

namespace surfdiff {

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

// Atoms sorted into cubic bins of the largest cut-off radius: every atom that can reach a node
// lies in the 27 bins around the node's bin.
struct AtomBins {
  std::vector<float> atoms;  // 4 floats an atom: x, y, z, 1/(2σ²), in bin order
  std::vector<int> start;    // nbins + 1
  int bx = 0, by = 0, bz = 0;
  Vec3 origin;
  float size = 1;
};

AtomBins bin_atoms(const std::vector<DensityAtom>& atoms, const Lattice& lattice, float cutoff_sigma) {
  AtomBins b;
  float max_sigma = 0;
  for (const DensityAtom& a : atoms) max_sigma = std::max(max_sigma, a.sigma);
  b.size = std::max(cutoff_sigma * max_sigma, lattice.spacing);
  b.origin = lattice.origin;
  const Vec3 extent = lattice.node(lattice.nx - 1, lattice.ny - 1, lattice.nz - 1) - lattice.origin;
  b.bx = int(extent.x / b.size) + 1;
  b.by = int(extent.y / b.size) + 1;
  b.bz = int(extent.z / b.size) + 1;
  const std::size_t nbins = std::size_t(b.bx) * b.by * b.bz;
  std::vector<int> bin_of(atoms.size());
  std::vector<int> count(nbins + 1, 0);
  for (std::size_t a = 0; a < atoms.size(); ++a) {
    const Vec3 u = (atoms[a].position - b.origin) / b.size;
    const int x = std::clamp(int(std::floor(u.x)), 0, b.bx - 1);
    const int y = std::clamp(int(std::floor(u.y)), 0, b.by - 1);
    const int z = std::clamp(int(std::floor(u.z)), 0, b.bz - 1);
    bin_of[a] = x + b.bx * (y + b.by * z);
    ++count[std::size_t(bin_of[a]) + 1];
  }
  b.start.assign(nbins + 1, 0);
  for (std::size_t i = 1; i <= nbins; ++i) b.start[i] = b.start[i - 1] + count[i];
  std::vector<int> fill(b.start.begin(), b.start.end() - 1);
  b.atoms.resize(4 * atoms.size());
  for (std::size_t a = 0; a < atoms.size(); ++a) {
    const int slot = fill[std::size_t(bin_of[a])]++;
    const DensityAtom& at = atoms[a];
    b.atoms[4 * slot + 0] = at.position.x;
    b.atoms[4 * slot + 1] = at.position.y;
    b.atoms[4 * slot + 2] = at.position.z;
    b.atoms[4 * slot + 3] = 1.0f / (2.0f * at.sigma * at.sigma);
  }
  return b;
}

// The serial reference: the same gather, in the same order, as the kernel.
void gather_serial(const AtomBins& b, const Lattice& l, float half_cut2, std::vector<float>& rho) {
  for (int k = 0; k < l.nz; ++k)
    for (int j = 0; j < l.ny; ++j)
      for (int i = 0; i < l.nx; ++i) {
        const Vec3 p = l.origin + Vec3(float(i), float(j), float(k)) * l.spacing;
        const int cx = int(std::floor((p.x - b.origin.x) / b.size));
        const int cy = int(std::floor((p.y - b.origin.y) / b.size));
        const int cz = int(std::floor((p.z - b.origin.z) / b.size));
        float sum = 0;
        for (int z = cz - 1; z <= cz + 1; ++z) {
          if (z < 0 || z >= b.bz) continue;
          for (int y = cy - 1; y <= cy + 1; ++y) {
            if (y < 0 || y >= b.by) continue;
            for (int x = cx - 1; x <= cx + 1; ++x) {
              if (x < 0 || x >= b.bx) continue;
              const int bin = x + b.bx * (y + b.by * z);
              for (int a = b.start[bin]; a < b.start[bin + 1]; ++a) {
                const float* at = &b.atoms[4 * std::size_t(a)];
                const float dx = p.x - at[0], dy = p.y - at[1], dz = p.z - at[2];
                const float e = (dx * dx + dy * dy + dz * dz) * at[3];
                if (e < half_cut2) sum += std::exp(-e);
              }
            }
          }
        }
        rho[l.index(i, j, k)] = sum;
      }
}

void gather_opencl(const AtomBins& b, const Lattice& l, float half_cut2, std::vector<float>& rho,
                   const ocl::Context& ctx) {
  ocl::Buffer d_rho = ctx.buffer(rho.size() * sizeof(float), CL_MEM_WRITE_ONLY);
  ocl::Buffer d_atoms = ctx.upload(b.atoms, CL_MEM_READ_ONLY);
  ocl::Buffer d_start = ctx.upload(b.start, CL_MEM_READ_ONLY);
  ocl::Kernel k = ctx.kernel("gaussian_density.cl", "gaussian_density");
  const cl_float4 origin = {{l.origin.x, l.origin.y, l.origin.z, 0.0f}};
  const cl_float4 bin_origin = {{b.origin.x, b.origin.y, b.origin.z, 0.0f}};
  k.args(d_rho, cl_int(l.nx), cl_int(l.ny), cl_int(l.nz), origin, cl_float(l.spacing), d_atoms,
         d_start, cl_int(b.bx), cl_int(b.by), cl_int(b.bz), bin_origin, cl_float(b.size),
         cl_float(half_cut2));
  const std::size_t n[3] = {std::size_t(l.nx), std::size_t(l.ny), std::size_t(l.nz)};
  const std::size_t local[3] = {32, 2, 1};
  ctx.launch3d(k, n, local);
  ctx.download(d_rho, rho);
}

}  // namespace

Density gaussian_density(const std::vector<DensityAtom>& atoms, const Lattice& lattice,
                         const DensityOptions& o, const ocl::Context* ctx) {
  o.validate();
  if (lattice.voxels() > o.max_voxels)
    throw InputError("--max-voxels", "the lattice has " + std::to_string(lattice.voxels()) + " voxels (about " +
                                         std::to_string(lattice.voxels() * 4 / 1000000) +
                                         " MB per float field), more than the budget of " +
                                         std::to_string(o.max_voxels) + "; raise --max-voxels");
  Density d;
  d.field.lattice = lattice;
  d.field.values.assign(lattice.voxels(), 0.0f);
  const AtomBins bins = bin_atoms(atoms, lattice, o.cutoff_sigma);
  const float half_cut2 = 0.5f * o.cutoff_sigma * o.cutoff_sigma;
  if (ctx)
    gather_opencl(bins, lattice, half_cut2, d.field.values, *ctx);
  else
    gather_serial(bins, lattice, half_cut2, d.field.values);

  // The sparse OpenVDB copy: zero (beyond every cut-off) is the background.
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
  openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(box, d.field.values.data());
  openvdb::tools::copyFromDense(dense, *vdb->grid, 0.0f);
  d.vdb_active_voxels = vdb->grid->activeVoxelCount();
  d.vdb = std::move(vdb);
  return d;
}

void write_vdb(const Density& d, const std::string& path) {
  if (!d.vdb) throw InputError(path, "no density grid to write");
  openvdb::io::File file(path);
  openvdb::GridPtrVec grids{d.vdb->grid};
  file.write(grids);
  file.close();
}

}  // namespace surfdiff
