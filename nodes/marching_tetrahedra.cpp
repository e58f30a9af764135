#include "nodes/marching_tetrahedra.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "nodes/tetrahedra_tables.hpp"

namespace surfdiff {

namespace {

// A value exactly at iso would put a vertex on a lattice node, where several edges would each
// make their own copy of it; nudging such values just inside keeps every vertex strictly
// inside its edge.
inline float nudged(float v, float iso) { return v == iso ? iso * (1.0f + 1e-6f) : v; }

struct Extractor {
  const ScalarField& f;
  float iso;
  Surface& out;
  // The vertex on each edge that starts at a node (7 directions), −1 = none yet, for the two
  // node planes that the cells of plane k touch (k and k + 1, by parity): begin_plane(k)
  // clears the plane that cells k − 1 alone used, so the slots stay small enough for the cache
  // while each edge's vertex is still made once, in the same order as with a slot per node.
  std::vector<std::int32_t> edge_vertex =
      std::vector<std::int32_t>(2 * 7 * std::size_t(f.lattice.nx) * std::size_t(f.lattice.ny), -1);

  float value(std::size_t node) const { return nudged(f.values[node], iso); }

  // The slots set in each half since it was last cleared: clearing them alone leaves the half
  // as a fill would, without writing the (mostly untouched) rest.
  std::vector<std::size_t> set_slots[2] = {};

  void begin_plane(int k) {
    std::vector<std::size_t>& set = set_slots[(k + 1) & 1];
    for (const std::size_t slot : set) edge_vertex[slot] = -1;
    set.clear();
  }

  std::uint32_t vertex_on_edge(int i, int j, int k, int p, int q) {
    const int dir = q & ~p;
    const int* dp = tetrahedra::kDirection[p];
    const int* dd = tetrahedra::kDirection[dir];
    const int ai = i + dp[0], aj = j + dp[1], ak = k + dp[2];
    const std::size_t a = f.lattice.index(ai, aj, ak);
    const std::size_t in_plane = std::size_t(ai) + std::size_t(f.lattice.nx) * std::size_t(aj);
    const std::size_t planes = std::size_t(ak & 1) * std::size_t(f.lattice.nx) * std::size_t(f.lattice.ny);
    const std::size_t at = 7 * (planes + in_plane) + std::size_t(dir - 1);
    std::int32_t& slot = edge_vertex[at];
    if (slot >= 0) return std::uint32_t(slot);
    set_slots[ak & 1].push_back(at);
    const std::size_t b = f.lattice.index(ai + dd[0], aj + dd[1], ak + dd[2]);
    const float fa = value(a), fb = value(b);
    const float t = (iso - fa) / (fb - fa);
    const Vec3 pa = f.lattice.node(ai, aj, ak);
    const Vec3 step = Vec3(float(dd[0]), float(dd[1]), float(dd[2])) * f.lattice.spacing;
    slot = std::int32_t(out.mesh.positions.size());
    out.mesh.positions.push_back(pa + step * t);
    return std::uint32_t(slot);
  }

  // Adds triangle (a, b, c) turned so that its normal has a positive dot with `outward`.
  void emit(std::uint32_t a, std::uint32_t b, std::uint32_t c, const Vec3& outward) {
    const auto& P = out.mesh.positions;
    const Vec3 n = cross(P[b] - P[a], P[c] - P[a]);
    if (dot(n, outward) < 0) std::swap(b, c);
    out.mesh.triangles.push_back({a, b, c});
  }

  // Cell (i, j, k), whose corners c with bit c of inside_mask are inside (neither none nor all).
  void cell(int i, int j, int k, int inside_mask) {
    Vec3 corner[8];
    for (int c = 0; c < 8; ++c) {
      const int* d = tetrahedra::kDirection[c];
      corner[c] = Vec3(float(d[0]), float(d[1]), float(d[2]));
    }
    out.active[f.lattice.index(i, j, k)] = 1;

    for (const auto& tet : tetrahedra::kCorners) {
      int in[4], outv[4], nin = 0, nout = 0;
      for (int c : tet) (inside_mask >> c & 1 ? in[nin++] : outv[nout++]) = c;
      if (nin == 0 || nout == 0) continue;
      // Any vector from the inside corners to the outside ones points down the density.
      Vec3 mean_in, mean_out;
      for (int a = 0; a < nin; ++a) mean_in += corner[in[a]] / float(nin);
      for (int a = 0; a < nout; ++a) mean_out += corner[outv[a]] / float(nout);
      const Vec3 outward = mean_out - mean_in;
      auto edge = [&](int p, int q) {
        return (p & ~q) == 0 ? vertex_on_edge(i, j, k, p, q) : vertex_on_edge(i, j, k, q, p);
      };
      if (nin == 1 || nout == 1) {
        const int apex = nin == 1 ? in[0] : outv[0];
        const int* rest = nin == 1 ? outv : in;
        emit(edge(apex, rest[0]), edge(apex, rest[1]), edge(apex, rest[2]), outward);
      } else {
        // Two in, two out: the four crossed edges form the cycle i0o0, i0o1, i1o1, i1o0.
        const std::uint32_t e00 = edge(in[0], outv[0]), e01 = edge(in[0], outv[1]),
                            e11 = edge(in[1], outv[1]), e10 = edge(in[1], outv[0]);
        emit(e00, e01, e11, outward);
        emit(e00, e11, e10, outward);
      }
    }
  }
};

}  // namespace

namespace {

// Row (j, k) of cells: how many of the 4 corners (i, j..j+1, k..k+1) of each column i are on the
// inside (≥ iso, nudged), so that cell i has column[i] + column[i + 1] of its 8 (the loop
// vectorises: a lattice's cells are tested at a fraction of a nanosecond each).
void inside_columns(const ScalarField& density, float iso, int j, int k, std::vector<std::uint8_t>& column) {
  const Lattice& l = density.lattice;
  const float* r00 = &density.values[l.index(0, j, k)];
  const float* r10 = &density.values[l.index(0, j + 1, k)];
  const float* r01 = &density.values[l.index(0, j, k + 1)];
  const float* r11 = &density.values[l.index(0, j + 1, k + 1)];
  for (int i = 0; i < l.nx; ++i)
    column[std::size_t(i)] = std::uint8_t((nudged(r00[i], iso) >= iso) + (nudged(r10[i], iso) >= iso) +
                                          (nudged(r01[i], iso) >= iso) + (nudged(r11[i], iso) >= iso));
}

bool crossed(const std::vector<std::uint8_t>& column, int i) {
  const int inside = column[std::size_t(i)] + column[std::size_t(i + 1)];
  return inside != 0 && inside != 8;
}

// A cell the surface crosses: its indices and which of its corners are inside.
struct CrossedCell {
  int i, j, k, inside_mask;
};

// The crossed cells, k slowest, then j, then i.
std::vector<CrossedCell> crossed_cells(const ScalarField& density, float iso) {
  const Lattice& l = density.lattice;
  std::vector<CrossedCell> cells;
  std::vector<std::uint8_t> column(std::size_t(l.nx));
  for (int k = 0; k + 1 < l.nz; ++k)
    for (int j = 0; j + 1 < l.ny; ++j) {
      inside_columns(density, iso, j, k, column);
      for (int i = 0; i + 1 < l.nx; ++i) {
        if (!crossed(column, i)) continue;
        int mask = 0;
        for (int c = 0; c < 8; ++c) {
          const int* d = tetrahedra::kDirection[c];
          if (nudged(density.values[l.index(i + d[0], j + d[1], k + d[2])], iso) >= iso) mask |= 1 << c;
        }
        cells.push_back({i, j, k, mask});
      }
    }
  return cells;
}

// The triangles a cell of this inside mask makes: one per tetrahedron with one or three corners
// inside, two per tetrahedron with two.
std::size_t triangles_of(int inside_mask) {
  std::size_t n = 0;
  for (const auto& tet : tetrahedra::kCorners) {
    int inside = 0;
    for (int c : tet) inside += inside_mask >> c & 1;
    n += inside == 2 ? 2 : inside == 1 || inside == 3 ? 1 : 0;
  }
  return n;
}

}  // namespace

std::vector<std::uint8_t> active_cells(const ScalarField& density, float iso) {
  // A cell is active when its 8 corners are not all on one side of iso.
  const Lattice& l = density.lattice;
  std::vector<std::uint8_t> active(l.voxels(), 0);
  if (l.nx < 2) return active;
  std::vector<std::uint8_t> column(std::size_t(l.nx));
  for (int k = 0; k + 1 < l.nz; ++k)
    for (int j = 0; j + 1 < l.ny; ++j) {
      inside_columns(density, iso, j, k, column);
      std::uint8_t* out = &active[l.index(0, j, k)];
      for (int i = 0; i + 1 < l.nx; ++i) out[i] = crossed(column, i);
    }
  return active;
}

Surface marching_tetrahedra(const ScalarField& density, const MarchingTetrahedraOptions& o) {
  Surface s;
  s.lattice = density.lattice;
  s.iso = o.iso;
  s.active.assign(density.lattice.voxels(), 0);
  Extractor ex{density, o.iso, s};
  // Only the cells that the surface crosses (a few percent of a protein's lattice) are
  // extracted, in the order of a visit of every cell, into a mesh reserved for their triangles:
  // a CALB member at 1 Å, 4.9 -> 3.0 ms (median of 15).
  const std::vector<CrossedCell> cells = crossed_cells(density, o.iso);
  std::size_t triangles = 0;
  for (const CrossedCell& c : cells) triangles += triangles_of(c.inside_mask);
  s.mesh.triangles.reserve(triangles);
  s.mesh.positions.reserve(triangles / 2 + 1024);  // V = F/2 + 2 per closed component (less per handle)
  int plane = -1;
  for (const CrossedCell& c : cells) {
    for (; plane < c.k; ++plane) ex.begin_plane(plane + 1);
    ex.cell(c.i, c.j, c.k, c.inside_mask);
  }
  if (!o.normals) return s;
  // Outward normals from the density gradient, area-weighted face normals where it vanishes.
  s.mesh.normals.resize(s.mesh.positions.size());
  const std::vector<Vec3> face_based = vertex_normals(s.mesh);
  for (std::size_t v = 0; v < s.mesh.positions.size(); ++v) {
    const Vec3 g = density.gradient(s.mesh.positions[v]);
    s.mesh.normals[v] = norm(g) > 1e-12f ? -normalized(g) : face_based[v];
  }
  return s;
}

}  // namespace surfdiff
