#include "nodes/nearest_residue.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include "nodes/error.hpp"
#include "nodes/lattice.hpp"

namespace surfdiff {

std::string ResidueId::label() const {
  std::string s = chain.empty() ? "" : chain + ":";
  s += std::to_string(seqid);
  if (icode != ' ') s += icode;
  return s + " " + name;
}

namespace {

// Atoms bucketed into cubic cells; cells listed x fastest. Each cell's atoms (in index order) lie
// together in `positions`, from first[cell] to first[cell + 1], so that a search reads packed
// coordinates instead of whole Atom records.
struct AtomGrid {
  Vec3 lo;
  float cell = 4;
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::size_t> first;  // per cell, and one past the last
  std::vector<Vec3> positions;     // by cell
  std::vector<int> atom;           // by cell: the atom's index in the structure

  AtomGrid(const std::vector<Atom>& atoms, float cell_size) : cell(cell_size) {
    const float inf = std::numeric_limits<float>::infinity();
    lo = Vec3(inf, inf, inf);
    Vec3 hi(-inf, -inf, -inf);
    for (const Atom& a : atoms) {
      lo = Vec3(std::min(lo.x, a.position.x), std::min(lo.y, a.position.y), std::min(lo.z, a.position.z));
      hi = Vec3(std::max(hi.x, a.position.x), std::max(hi.y, a.position.y), std::max(hi.z, a.position.z));
    }
    nx = int((hi.x - lo.x) / cell) + 1, ny = int((hi.y - lo.y) / cell) + 1, nz = int((hi.z - lo.z) / cell) + 1;
    std::vector<std::size_t> cell_of(atoms.size());
    first.assign(std::size_t(nx) * ny * nz + 1, 0);
    for (std::size_t i = 0; i < atoms.size(); ++i) ++first[(cell_of[i] = index(clamp_cell(atoms[i].position))) + 1];
    for (std::size_t c = 1; c < first.size(); ++c) first[c] += first[c - 1];
    std::vector<std::size_t> next(first.begin(), first.end() - 1);
    positions.resize(atoms.size());
    atom.resize(atoms.size());
    for (std::size_t i = 0; i < atoms.size(); ++i) {
      const std::size_t slot = next[cell_of[i]]++;
      positions[slot] = atoms[i].position;
      atom[slot] = int(i);
    }
  }
  std::array<int, 3> clamp_cell(const Vec3& p) const {
    auto f = [&](float v, float l, int n) { return std::clamp(cell_floor((v - l) / cell, n), 0, n - 1); };
    return {f(p.x, lo.x, nx), f(p.y, lo.y, ny), f(p.z, lo.z, nz)};
  }
  std::size_t index(const std::array<int, 3>& c) const { return std::size_t(c[0]) + std::size_t(nx) * (c[1] + std::size_t(ny) * c[2]); }
};

// How far p is from every cell outside the box of cells c − R … c + R (a side of the box with no
// grid cell beyond it does not count); infinity once the box holds the whole grid.
float beyond_ring(const AtomGrid& g, const std::array<int, 3>& c, int R, const Vec3& p) {
  const float inf = std::numeric_limits<float>::infinity();
  float d = inf;
  const float pos[3] = {p.x, p.y, p.z}, lo[3] = {g.lo.x, g.lo.y, g.lo.z};
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int a = 0; a < 3; ++a) {
    if (c[a] - R > 0) d = std::min(d, pos[a] - (lo[a] + float(c[a] - R) * g.cell));
    if (c[a] + R < n[a] - 1) d = std::min(d, (lo[a] + float(c[a] + R + 1) * g.cell) - pos[a]);
  }
  return d;
}

// (squared distance, atom) as one integer whose order is theirs, by distance and then by atom
// index: a squared distance is ≥ +0 (never −0, never NaN here), and such floats order as their
// bits do. Taking the minimum of such keys compiles to a conditional move, where comparing the
// floats and then the indices made a branch that went one way or the other at random.
std::uint64_t candidate_key(float d2, int atom) {
  std::uint32_t bits;
  std::memcpy(&bits, &d2, sizeof bits);
  return (std::uint64_t(bits) << 32) | std::uint32_t(atom);  // atom −1: after every atom
}

// Offers every atom of the box of cells lo … hi to the running best (lowest index among equals).
// A row of the box's cells holds its atoms together in `positions`, so it is read as one run.
void search_box(const AtomGrid& g, const std::array<int, 3>& lo, const std::array<int, 3>& hi, const Vec3& p,
                int& best_atom, float& best_distance2) {
  std::uint64_t best = candidate_key(best_distance2, best_atom);
  const Vec3* positions = g.positions.data();
  const int* atom = g.atom.data();
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j) {
      const std::size_t end = g.first[g.index({hi[0], j, k}) + 1];
      for (std::size_t slot = g.first[g.index({lo[0], j, k})]; slot < end; ++slot) {
        const Vec3 d = positions[slot] - p;
        best = std::min(best, candidate_key(dot(d, d), atom[slot]));
      }
    }
  const std::uint32_t bits = std::uint32_t(best >> 32);
  std::memcpy(&best_distance2, &bits, sizeof bits);
  best_atom = int(std::uint32_t(best));
}

// The nearest atom to p (lowest index among equals). With a guess (an atom, e.g. the previous
// point's nearest), every atom at most as far as the guess lies in the cells that the cube of
// that half-width around p touches, so those cells decide (the cube widened beyond float
// rounding of the distances). Without one, or when that cube is large: the box of cells c − R …
// c + R around p's cell c, R = 1, 2, …, until every cell outside the box is farther from p than
// the best atom so far (by a margin that rounding cannot cross).
int nearest_atom(const AtomGrid& g, const std::vector<Atom>& atoms, const Vec3& p, int guess) {
  int best = -1;
  float best_d2 = std::numeric_limits<float>::infinity();
  if (guess >= 0) {
    const Vec3 d = atoms[std::size_t(guess)].position - p;
    const float h = std::sqrt(dot(d, d)) * (1 + 1e-5f) + 1e-5f;
    if (h <= 6.0f) {
      search_box(g, g.clamp_cell(p - Vec3(h, h, h)), g.clamp_cell(p + Vec3(h, h, h)), p, best, best_d2);
      return best;
    }
  }
  const std::array<int, 3> c = g.clamp_cell(p);
  for (int R = 1;; ++R) {
    const std::array<int, 3> lo = {std::max(0, c[0] - R), std::max(0, c[1] - R), std::max(0, c[2] - R)};
    const std::array<int, 3> hi = {std::min(g.nx - 1, c[0] + R), std::min(g.ny - 1, c[1] + R),
                                   std::min(g.nz - 1, c[2] + R)};
    search_box(g, lo, hi, p, best, best_d2);
    const float reach = beyond_ring(g, c, R, p);
    if (std::isinf(reach) || (best >= 0 && best_d2 < reach * reach * (1 - 1e-5f))) break;
  }
  return best;
}

}  // namespace

namespace {

// The structure's residues and each atom's, without points.
ResidueAssignment residues_of_atoms(const Structure& s) {
  if (s.atoms.empty()) throw InputError(s.path, "no atoms to assign surface points to");
  ResidueAssignment r;
  std::map<std::tuple<std::string, int, char>, int> index;
  for (const Atom& a : s.atoms) {
    const auto [it, added] = index.try_emplace({a.chain, a.seqid, a.icode}, int(r.residues.size()));
    if (added) r.residues.push_back({a.chain, a.seqid, a.icode, a.residue});
    r.atom_residue.push_back(it->second);
  }
  return r;
}

// r.point_residue for points[from …], searched.
void assign_points(const Structure& s, const std::vector<Vec3>& points, std::size_t from, float cell_size,
                   ResidueAssignment& r) {
  r.point_residue.resize(points.size());
  if (from >= points.size()) return;
  const AtomGrid grid(s.atoms, cell_size);
  int guess = -1;  // the previous point's atom: surface points come in runs of neighbours
  for (std::size_t i = from; i < points.size(); ++i) {
    guess = nearest_atom(grid, s.atoms, points[i], guess);
    r.point_residue[i] = r.atom_residue[std::size_t(guess)];
  }
}

}  // namespace

ResidueAssignment nearest_residues(const Structure& s, const std::vector<Vec3>& points, float cell_size) {
  ResidueAssignment r = residues_of_atoms(s);
  assign_points(s, points, 0, cell_size, r);
  return r;
}

ResidueAssignment nearest_residues(const Structure& s, const std::vector<Vec3>& points,
                                   const ResidueAssignment& known, float cell_size) {
  if (known.atom_residue.size() != s.atoms.size() || known.point_residue.size() > points.size())
    throw std::invalid_argument("nearest_residues: the known assignment is not of " + s.path +
                                " or has more points than given");
  ResidueAssignment r = known;
  assign_points(s, points, known.point_residue.size(), cell_size, r);
  return r;
}

}  // namespace surfdiff
