// The regular lattice every volume lives on, and a dense scalar field sampled on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "nodes/vec3.hpp"

namespace surfdiff {

// Nodes at origin + spacing·(i, j, k), 0 ≤ i < nx etc.; linear index i + nx·(j + ny·k)
// (x fastest). A cell is named by its lowest corner node. Lattices built by covering() have
// their origin on the global grid spacing·ℤ³, so two lattices of one spacing share nodes.
// floor(x) for 0 ≤ x < n, −1 below (and for NaN), n at or above: all a cell index of 0 … n − 1
// needs once it is clamped or compared, by truncation, since std::floor has no instruction on
// the x86-64 baseline (no SSE4.1) and the searches ask for several per point.
inline int cell_floor(float x, int n) {
  if (!(x >= 0.0f)) return -1;
  return x < float(n) ? int(x) : n;
}

struct Lattice {
  Vec3 origin;
  float spacing = 1.0f;  // Δ, Å
  int nx = 0, ny = 0, nz = 0;

  std::size_t voxels() const { return std::size_t(nx) * ny * nz; }
  std::size_t index(int i, int j, int k) const { return std::size_t(i) + std::size_t(nx) * (j + std::size_t(ny) * k); }
  Vec3 node(int i, int j, int k) const { return origin + Vec3(float(i), float(j), float(k)) * spacing; }
  // Continuous lattice coordinates of a world position.
  Vec3 to_lattice(const Vec3& p) const { return (p - origin) / spacing; }
  // The cell holding p for trilinear interpolation: corner (i, j, k), upper corner (i1, j1, k1)
  // and fractions; positions outside are clamped to the box (never wrapped).
  struct Cell {
    int i, j, k, i1, j1, k1;
    float fx, fy, fz;
  };
  Cell cell_of(const Vec3& p) const;
  bool operator==(const Lattice& o) const {
    return origin == o.origin && spacing == o.spacing && nx == o.nx && ny == o.ny && nz == o.nz;
  }

  // The smallest lattice of this spacing, aligned to spacing·ℤ³, holding [lo − pad, hi + pad].
  static Lattice covering(const Vec3& lo, const Vec3& hi, float spacing, float pad);
};

// A dense float field on a lattice (density, potential, one GVF component).
struct ScalarField {
  Lattice lattice;
  std::vector<float> values;  // lattice.voxels() values, x fastest

  float at(int i, int j, int k) const { return values[lattice.index(i, j, k)]; }
  // Trilinear interpolation; positions outside the lattice are clamped to its boundary.
  float sample(const Vec3& p) const;
  // Gradient (per Å): central differences at the nodes (one-sided at the boundary),
  // trilinearly interpolated; clamped like sample(). The kernels use the same definition.
  Vec3 gradient(const Vec3& p) const;
  // (value, ∂x, ∂y, ∂z) per node, 4 floats a node: the layout the OpenCL kernels sample.
  std::vector<float> packed_with_gradient() const;
  // The same into out, which holds 4 floats a node.
  void pack_with_gradient(float* out) const;
  // True when p lies inside the lattice's box (no clamping needed).
  bool contains(const Vec3& p) const;
};

// A 64-bit FNV-1a-style hash of n floats' bits, four lanes at a time (memory-bound), by which a
// field is recognised by its content, not by its address.
std::uint64_t content_hash(const float* f, std::size_t n);

// Trilinear sample of a packed (value, ∂x, ∂y, ∂z) lattice at world position p, clamped like
// ScalarField::sample; the same arithmetic as sample_packed() in the OpenCL kernels.
void sample_packed(const float* packed, const Lattice& lattice, const Vec3& p, float out[4]);
inline void sample_packed(const std::vector<float>& packed, const Lattice& lattice, const Vec3& p, float out[4]) {
  sample_packed(packed.data(), lattice, p, out);
}

}  // namespace surfdiff
