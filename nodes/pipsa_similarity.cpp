#include "nodes/pipsa_similarity.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "nodes/descriptors.hpp"

namespace surfdiff {

SkinAtoms skin_atoms(const Structure& s, const RigidTransform& to_frame) {
  SkinAtoms a;
  for (const Atom& atom : s.atoms) {
    if (atom.hydrogen) continue;
    a.centres.push_back(to_frame.apply(atom.position));
    a.radii.push_back(atom.radius);
  }
  return a;
}

namespace {

// The box of the atoms' centres and their largest radius (an empty box, lo > hi, without atoms).
struct AtomBox {
  Vec3 lo, hi;
  float r_max = 0;
  explicit AtomBox(const SkinAtoms& atoms) {
    const float inf = std::numeric_limits<float>::infinity();
    lo = Vec3(inf, inf, inf), hi = Vec3(-inf, -inf, -inf);
    for (std::size_t i = 0; i < atoms.centres.size(); ++i) {
      const Vec3& c = atoms.centres[i];
      lo = Vec3(std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z));
      hi = Vec3(std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z));
      r_max = std::max(r_max, atoms.radii[i]);
    }
  }
};

}  // namespace

Lattice skin_lattice(const SkinAtoms& atoms, float spacing, const PipsaOptions& o) {
  const AtomBox box(atoms);
  return Lattice::covering(box.lo, box.hi, spacing, box.r_max + o.probe_radius + o.skin_thickness + spacing);
}

namespace {

// A skin lattice's nodes on the global grid of its spacing: node (i, j, k) is at spacing ×
// (first + index) on each axis, the lattice's first indices rounded from its origin once.
struct SkinGrid {
  explicit SkinGrid(const Lattice& L)
      : s(L.spacing), i0(int(std::lround(L.origin.x / s))), j0(int(std::lround(L.origin.y / s))),
        k0(int(std::lround(L.origin.z / s))) {}
  float x(int i) const { return float(i0 + i) * s; }
  float y(int j) const { return float(j0 + j) * s; }
  float z(int k) const { return float(k0 + k) * s; }
  Vec3 node(int i, int j, int k) const { return Vec3(x(i), y(j), z(k)); }
  float s;
  int i0, j0, k0;
};

}  // namespace

Vec3 skin_node(const Lattice& L, int i, int j, int k) { return SkinGrid(L).node(i, j, k); }

namespace {

// A node's flags: some atom's outer skin sphere holds it (|x − c| − r ≤ probe + skin), some
// atom's probe sphere holds it (|x − c| − r < probe).
constexpr std::uint8_t kReached = 1, kBlocked = 2;

// The squared distances below which a node is certainly inside a sphere of radius R and above
// which it is certainly outside, as far as float rounding of |x − c| − r is concerned; between
// them (a shell 1e-4·R thick) the exact expression decides. R ≤ 0 leaves every node to it.
struct SquaredBounds {
  float inside, outside;
  explicit SquaredBounds(float R) {
    constexpr float margin = 1e-4f;
    const bool usable = R > 0;
    inside = usable ? (R * (1 - margin)) * (R * (1 - margin)) : -1.0f;
    outside = usable ? (R * (1 + margin)) * (R * (1 + margin)) : std::numeric_limits<float>::infinity();
  }
};

// Nodes lo..hi of a lattice row (empty when lo > hi).
struct Span {
  int lo, hi;
  Span within(int a, int b) const { return {std::max(lo, a), std::min(hi, b)}; }
};

// The nodes of a row whose dx² + yz is below `bound` (Å²), the row at squared distance yz from
// the centre's line and the centre at lattice x-coordinate cx. The span's own rounding (of cx, yz
// and the root) is near 1e-6 relative, well inside SquaredBounds' margin: with an `inside` bound
// every node of it is certainly in the sphere, with an `outside` bound none beyond it is.
Span chord(float bound, float yz, float cx, float inv_spacing) {
  const float room = bound - yz;
  if (!(room >= 0)) return {1, 0};
  if (std::isinf(room)) return {INT_MIN / 2, INT_MAX / 2};
  const float h = std::sqrt(room) * inv_spacing;
  const float lo = cx - h, hi = cx + h;  // within the atom's cube, far inside int's range
  const int lo_int = int(lo), hi_int = int(hi);  // truncated; then ceil and floor exactly
  return {lo_int + (float(lo_int) < lo), hi_int - (float(hi_int) > hi)};
}

// One atom's marks on the lattice: whole spans where its spheres certainly hold a row's nodes,
// the exact test on the few nodes within rounding of either sphere's surface.
class AtomMarks {
 public:
  // With `blocked_only`, only kBlocked is decided (kReached may be set near the probe sphere).
  AtomMarks(const Lattice& L, const PipsaOptions& o, Vec3 centre, float radius, std::vector<std::uint8_t>& flags,
            bool blocked_only = false)
      : L_(L), o_(o), centre_(centre), radius_(radius), outer_(o.probe_radius + o.skin_thickness),
        reach_(radius + outer_), probe_(radius + o.probe_radius), inv_spacing_(1 / L.spacing), grid_(L),
        flags_(flags), blocked_only_(blocked_only) {}

  // Row (j, k) of the atom's cube, whose columns are first..last; only the nodes of `runs` (runs
  // of the row, in order) are marked.
  void row(int j, int k, int first, int last, const Span* runs, const Span* runs_end) {
    j_ = j, k_ = k;
    const float dy = grid_.y(j) - centre_.y, dz = grid_.z(k) - centre_.z;
    yz_ = dy * dy + dz * dz;
    const float cx = centre_.x * inv_spacing_ - float(grid_.i0);
    const Span may_block = chord(probe_.outside, yz_, cx, inv_spacing_);
    const Span possible = (blocked_only_ ? may_block : chord(reach_.outside, yz_, cx, inv_spacing_)).within(first, last);
    if (possible.lo > possible.hi) return;
    const Span reached = blocked_only_ ? Span{1, 0} : chord(reach_.inside, yz_, cx, inv_spacing_);
    const Span blocked = chord(probe_.inside, yz_, cx, inv_spacing_);
    for (const Span* run = runs; run != runs_end; ++run) {
      const Span part = possible.within(run->lo, run->hi);
      if (part.lo > part.hi) continue;
      if (!blocked_only_) {
        const Span part_reached = reached.within(part.lo, part.hi);
        mark(part_reached, kReached);
        test_outside(part, part_reached);
      }
      const Span part_may_block = may_block.within(part.lo, part.hi);
      const Span part_blocked = blocked.within(part_may_block.lo, part_may_block.hi);
      mark(part_blocked, kBlocked);
      test_outside(part_may_block, part_blocked);
    }
  }

 private:
  void mark(Span s, std::uint8_t bits) {
    std::uint8_t* row = flags_.data() + L_.index(0, j_, k_);
    for (int i = s.lo; i <= s.hi; ++i) row[i] |= bits;
  }
  // The nodes of `outer` that are not in `inner` (all of them when inner is empty).
  void test_outside(Span outer, Span inner) {
    if (inner.lo > inner.hi) inner = {outer.hi + 1, outer.hi};
    for (int i = outer.lo; i < inner.lo; ++i) test(i);
    for (int i = std::max(inner.hi + 1, outer.lo); i <= outer.hi; ++i) test(i);
  }
  void test(int i) {
    const float dx = grid_.x(i) - centre_.x;
    const float q = dx * dx + yz_;
    if (q > reach_.outside) return;
    std::uint8_t& f = flags_[L_.index(i, j_, k_)];
    if (q < reach_.inside && q > probe_.outside) {
      f |= kReached;
    } else if (q < probe_.inside) {
      f |= kBlocked;
    } else {
      const float d = norm(grid_.node(i, j_, k_) - centre_) - radius_;
      if (d <= outer_) f |= kReached;
      if (d < o_.probe_radius) f |= kBlocked;
    }
  }

  const Lattice& L_;
  const PipsaOptions& o_;
  const Vec3 centre_;
  const float radius_, outer_;
  const SquaredBounds reach_, probe_;
  const float inv_spacing_;
  const SkinGrid grid_;
  std::vector<std::uint8_t>& flags_;
  const bool blocked_only_;
  int j_ = 0, k_ = 0;
  float yz_ = 0;
};

// The runs of non-zero nodes of every lattice row (rows j fastest, then k), or each row whole.
struct RowRuns {
  std::vector<std::size_t> first;  // per row, and one past the last row: into spans
  std::vector<Span> spans;

  RowRuns(const Lattice& L, const std::vector<std::uint8_t>* within) {
    const std::size_t rows = std::size_t(L.ny) * L.nz;
    first.reserve(rows + 1);
    for (std::size_t r = 0; r < rows; ++r) {
      first.push_back(spans.size());
      if (!within) {
        spans.push_back({0, L.nx - 1});
        continue;
      }
      const std::uint8_t* row = within->data() + r * std::size_t(L.nx);
      for (int i = 0; i < L.nx;) {
        if (!row[i]) {
          ++i;
          continue;
        }
        const int lo = i;
        while (i < L.nx && row[i]) ++i;
        spans.push_back({lo, i - 1});
      }
    }
    first.push_back(spans.size());
  }
  const Span* begin(int j, int k, const Lattice& L) const { return spans.data() + first[row(j, k, L)]; }
  const Span* end(int j, int k, const Lattice& L) const { return spans.data() + first[row(j, k, L) + 1]; }
  static std::size_t row(int j, int k, const Lattice& L) { return std::size_t(j) + std::size_t(L.ny) * k; }
};

// Every atom's marks on the runs of its cube: the cube of its outer sphere, or with
// `blocked_only` that of its probe sphere (one node wider, against rounding; never wider than the
// outer one, which bounds the nodes an atom's definition involves).
void mark_atoms(const SkinAtoms& atoms, const Lattice& L, const PipsaOptions& o, const RowRuns& runs,
                std::vector<std::uint8_t>& flags, bool blocked_only) {
  const float outer = o.probe_radius + o.skin_thickness;
  for (std::size_t a = 0; a < atoms.centres.size(); ++a) {
    const Vec3 c = L.to_lattice(atoms.centres[a]);
    const float full = (atoms.radii[a] + outer) / L.spacing;
    const float reach = blocked_only ? std::min(full, (atoms.radii[a] + o.probe_radius) / L.spacing + 1) : full;
    const int i0 = std::max(0, int(std::floor(c.x - reach))), i1 = std::min(L.nx - 1, int(std::ceil(c.x + reach)));
    const int j0 = std::max(0, int(std::floor(c.y - reach))), j1 = std::min(L.ny - 1, int(std::ceil(c.y + reach)));
    const int k0 = std::max(0, int(std::floor(c.z - reach))), k1 = std::min(L.nz - 1, int(std::ceil(c.z + reach)));
    AtomMarks marks(L, o, atoms.centres[a], atoms.radii[a], flags, blocked_only);
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j) {
        const Span* first = runs.begin(j, k, L);
        const Span* last = runs.end(j, k, L);
        while (first != last && first->hi < i0) ++first;  // the runs that meet the atom's cube
        while (last != first && (last - 1)->lo > i1) --last;
        if (first != last) marks.row(j, k, i0, i1, first, last);
      }
  }
}

// The atoms binned in cubic cells whose side is the widest outer sphere's radius (with room for
// rounding), so that every atom that can reach a point lies in the 27 cells around it.
class AtomCells {
 public:
  AtomCells(const SkinAtoms& atoms, const PipsaOptions& o) : atoms_(atoms), outer_(o.probe_radius + o.skin_thickness) {
    const AtomBox box(atoms);
    lo_ = box.lo;
    for (const float r : atoms.radii) {
      const SquaredBounds b(r + outer_);
      inside_.push_back(b.inside), outside_.push_back(b.outside);
    }
    side_ = (box.r_max + outer_) * 1.01f + 1e-3f;
    for (int d = 0; d < 3; ++d) n_[d] = atoms.centres.empty() ? 0 : 1 + int((axis(box.hi, d) - axis(lo_, d)) / side_);
    std::vector<std::size_t> cell(atoms.centres.size());
    start_.assign(std::size_t(n_[0]) * n_[1] * n_[2] + 1, 0);
    for (std::size_t a = 0; a < cell.size(); ++a) {
      const Vec3& c = atoms.centres[a];
      cell[a] = index(int((c.x - lo_.x) / side_), int((c.y - lo_.y) / side_), int((c.z - lo_.z) / side_));
      ++start_[cell[a] + 1];
    }
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    atom_.resize(cell.size());
    std::vector<std::size_t> next(start_.begin(), start_.end() - 1);
    for (std::size_t a = 0; a < cell.size(); ++a) atom_[next[cell[a]]++] = int(a);
  }

  // Whether some atom's outer sphere holds node x (|x − c| − r ≤ outer, the exact expression
  // deciding within rounding of the sphere). The atoms `guess` and `guess2` (the last found in
  // x's row and in its column) are tried first, then x's own cell, then the other 26; both
  // guesses are set to the atom found.
  bool reaches(const Vec3& x, int& guess, int& guess2) const {
    if (guess >= 0 && reached_by(x, guess)) return guess2 = guess, true;
    if (guess2 >= 0 && reached_by(x, guess2)) return guess = guess2, true;
    int lo[3], hi[3], own[3];
    for (int d = 0; d < 3; ++d) {
      const float u = (axis(x, d) - axis(lo_, d)) / side_;
      if (!(u > -2 && u < float(n_[d]) + 1)) return false;  // more than a cell beyond every atom (or NaN)
      own[d] = int(std::floor(u));
      lo[d] = std::max(0, own[d] - 1), hi[d] = std::min(n_[d] - 1, own[d] + 1);
      if (lo[d] > hi[d]) return false;  // no cell within reach on this axis
    }
    bool inside = true;
    for (int d = 0; d < 3; ++d) inside = inside && own[d] >= 0 && own[d] < n_[d];
    const std::size_t first = inside ? index(own[0], own[1], own[2]) : start_.size();
    if (inside)
      for (std::size_t n = start_[first]; n < start_[first + 1]; ++n)
        if (reached_by(x, atom_[n])) return guess = guess2 = atom_[n], true;
    for (int k = lo[2]; k <= hi[2]; ++k)
      for (int j = lo[1]; j <= hi[1]; ++j)
        for (std::size_t c = index(lo[0], j, k), e = index(hi[0], j, k); c <= e; ++c)
          for (std::size_t n = start_[c]; c != first && n < start_[c + 1]; ++n)
            if (reached_by(x, atom_[n])) return guess = guess2 = atom_[n], true;
    return false;
  }

 private:
  bool reached_by(const Vec3& x, int a) const {
    const Vec3& c = atoms_.centres[a];
    const float dx = x.x - c.x, dy = x.y - c.y, dz = x.z - c.z;
    const float q = dx * dx + (dy * dy + dz * dz);
    if (q > outside_[a]) return false;
    return q < inside_[a] || norm(x - c) - atoms_.radii[a] <= outer_;
  }
  static float axis(const Vec3& v, int d) { return d == 0 ? v.x : d == 1 ? v.y : v.z; }
  std::size_t index(int i, int j, int k) const { return std::size_t(i) + std::size_t(n_[0]) * (j + std::size_t(n_[1]) * k); }

  const SkinAtoms& atoms_;
  const float outer_;
  Vec3 lo_;
  float side_ = 1;
  int n_[3] = {0, 0, 0};
  std::vector<float> inside_, outside_;  // per atom: SquaredBounds of its outer sphere
  std::vector<std::size_t> start_;       // per cell, and one past the last: into atom_
  std::vector<int> atom_;
};

}  // namespace

// The mask is min_a(|x − c_a| − r_a) ∈ [probe, outer] over the nodes of each atom's cube, i.e.
// some atom reaches x within outer and none within probe. Each atom marks its spheres row by
// row (AtomMarks); only nodes within rounding of a sphere's surface evaluate |x − c| − r, the
// same float expression as a node-by-node minimum, so the mask is the same bit for bit.
std::vector<std::uint8_t> skin_mask(const SkinAtoms& atoms, const Lattice& L, const PipsaOptions& o) {
  std::vector<std::uint8_t> flags(L.voxels(), 0);
  mark_atoms(atoms, L, o, RowRuns(L, nullptr), flags, false);
  for (std::uint8_t& f : flags) f = f == kReached;
  return flags;
}

// Each node's flags depend only on the atoms whose cubes hold it, so deciding the runs of
// `within` alone gives those nodes the mask of the whole lattice. There the atoms mark only their
// probe spheres (a third of the rows of their outer cubes); a node left unblocked then asks the
// atoms about it for one whose outer sphere holds it, trying first the one that held the node
// before it in its row or in its column: for the 50k nodes of the target's skin of a CALB pair
// at 1 Å, 4.0 ms against 9.6 ms for marking the outer spheres too (6.6 against
// 16.5 ms at 0.75 Å). Each (node, atom) decision is the same test either way.
std::vector<std::uint8_t> skin_mask(const SkinAtoms& atoms, const Lattice& L, const PipsaOptions& o,
                                    const std::vector<std::uint8_t>& within) {
  if (within.size() != L.voxels()) throw std::invalid_argument("skin_mask: `within` is not one value per node");
  const RowRuns runs(L, &within);
  std::vector<std::uint8_t> flags(L.voxels(), 0);
  mark_atoms(atoms, L, o, runs, flags, true);
  const AtomCells cells(atoms, o);
  const SkinGrid grid(L);
  int guess = -1;
  std::vector<int> column(L.nx, -1);
  for (int k = 0; k < L.nz; ++k)
    for (int j = 0; j < L.ny; ++j)
      for (const Span* run = runs.begin(j, k, L); run != runs.end(j, k, L); ++run) {
        std::uint8_t* row = flags.data() + L.index(0, j, k);
        for (int i = run->lo; i <= run->hi; ++i)
          row[i] = !(row[i] & kBlocked) && cells.reaches(grid.node(i, j, k), guess, column[i]);
      }
  return flags;
}

MoleculeSkin molecule_skin(const Structure& s, float spacing, const PipsaOptions& o) {
  const SkinAtoms atoms = skin_atoms(s, RigidTransform::identity());
  MoleculeSkin skin;
  skin.lattice = skin_lattice(atoms, spacing, o);
  skin.mask = skin_mask(atoms, skin.lattice, o);
  return skin;
}

PipsaSimilarity pipsa_similarity(const Structure& S, const ScalarAttribute& phi_S, const MoleculeSkin& T_skin,
                                 const ScalarAttribute& phi_T, const RigidTransform& source_to_target,
                                 const PipsaOptions& o) {
  const Lattice& L = T_skin.lattice;
  const std::vector<std::uint8_t> skin_S = skin_mask(skin_atoms(S, source_to_target), L, o, T_skin.mask);
  std::vector<Vec3> in_T, in_S;  // the region's nodes, in T's frame and in S's own frame
  const SkinGrid grid(L);
  for (int k = 0; k < L.nz; ++k)
    for (int j = 0; j < L.ny; ++j)
      for (int i = 0; i < L.nx; ++i)
        if (skin_S[L.index(i, j, k)]) {  // within T's skin, so in both
          in_T.push_back(grid.node(i, j, k));
          in_S.push_back(source_to_target.apply_inverse(in_T.back()));
        }
  std::vector<float> a, b;
  phi_S.sample(in_S, a);
  phi_T.sample(in_T, b);
  std::vector<float> ka, kb;
  PipsaSimilarity r;
  for (std::size_t n = 0; n < a.size(); ++n) {
    if (!std::isfinite(a[n]) || !std::isfinite(b[n])) {
      ++r.outside;
      continue;
    }
    ka.push_back(a[n]), kb.push_back(b[n]);
  }
  r.points = ka.size();
  r.SI = hodgkin_index(ka, kb, std::vector<double>(ka.size(), 1.0));
  r.ED = hodgkin_distance(r.SI);
  return r;
}

PipsaSimilarity pipsa_similarity(const Structure& S, const ScalarAttribute& phi_S, const Structure& T,
                                 const ScalarAttribute& phi_T, const RigidTransform& source_to_target,
                                 float spacing, const PipsaOptions& o) {
  return pipsa_similarity(S, phi_S, molecule_skin(T, spacing, o), phi_T, source_to_target, o);
}

}  // namespace surfdiff
