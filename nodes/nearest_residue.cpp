#include "nodes/nearest_residue.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "nodes/error.hpp"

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
    auto f = [&](float v, float l, int n) { return std::clamp(int(std::floor((v - l) / cell)), 0, n - 1); };
    return {f(p.x, lo.x, nx), f(p.y, lo.y, ny), f(p.z, lo.z, nz)};
  }
  std::size_t index(const std::array<int, 3>& c) const { return std::size_t(c[0]) + std::size_t(nx) * (c[1] + std::size_t(ny) * c[2]); }
};

// The nearest atom to p (lowest index among equals).
int nearest_atom(const AtomGrid& g, const Vec3& p) {
  const std::array<int, 3> c = g.clamp_cell(p);
  // Cells beyond ring R hold no atom nearer than R·cell minus p's distance outside the grid box.
  const Vec3 outside(std::max({g.lo.x - p.x, p.x - (g.lo.x + g.nx * g.cell), 0.0f}),
                     std::max({g.lo.y - p.y, p.y - (g.lo.y + g.ny * g.cell), 0.0f}),
                     std::max({g.lo.z - p.z, p.z - (g.lo.z + g.nz * g.cell), 0.0f}));
  const float slack = norm(outside);
  const int max_ring = std::max({g.nx, g.ny, g.nz});
  int best = -1;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (int R = 0; R <= max_ring; ++R) {
    for (int k = c[2] - R; k <= c[2] + R; ++k)
      for (int j = c[1] - R; j <= c[1] + R; ++j)
        for (int i = c[0] - R; i <= c[0] + R; ++i) {
          if (std::max({std::abs(i - c[0]), std::abs(j - c[1]), std::abs(k - c[2])}) != R) continue;
          if (i < 0 || j < 0 || k < 0 || i >= g.nx || j >= g.ny || k >= g.nz) continue;
          const std::size_t cell = g.index({i, j, k});
          for (std::size_t slot = g.first[cell]; slot < g.first[cell + 1]; ++slot) {
            const Vec3 d = g.positions[slot] - p;
            const float d2 = dot(d, d);
            const int a = g.atom[slot];
            if (d2 < best_d2 || (d2 == best_d2 && a < best)) best_d2 = d2, best = a;
          }
        }
    const float reach = float(R) * g.cell - slack;
    if (best >= 0 && reach > 0 && best_d2 <= reach * reach) break;
  }
  return best;
}

}  // namespace

ResidueAssignment nearest_residues(const Structure& s, const std::vector<Vec3>& points, float cell_size) {
  if (s.atoms.empty()) throw InputError(s.path, "no atoms to assign surface points to");
  ResidueAssignment r;
  std::map<std::tuple<std::string, int, char>, int> index;
  for (const Atom& a : s.atoms) {
    const auto [it, added] = index.try_emplace({a.chain, a.seqid, a.icode}, int(r.residues.size()));
    if (added) r.residues.push_back({a.chain, a.seqid, a.icode, a.residue});
    r.atom_residue.push_back(it->second);
  }
  const AtomGrid grid(s.atoms, cell_size);
  r.point_residue.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    r.point_residue[i] = r.atom_residue[std::size_t(nearest_atom(grid, points[i]))];
  return r;
}

}  // namespace surfdiff
