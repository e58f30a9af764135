// The split of a lattice cell into 6 tetrahedra around its body diagonal (corner 0 to corner 7
// in bit order, "corner 6" in the usual cube numbering), used by marching_tetrahedra.cpp.
#pragma once

namespace surfdiff::tetrahedra {

// Cell corners are named by bit masks: bit 0 = +x, bit 1 = +y, bit 2 = +z, so corner 0 is the
// cell's lowest node and corner 7 the opposite one. Each tetrahedron is a monotone path
// 0 → e_a → e_a + e_b → 7 for one permutation (a, b, c) of the axes; every edge of it joins a
// corner p to a corner q ⊃ p and so runs along a lattice direction q − p ∈ {1..7} (x, y, xy, z,
// xz, yz, xyz). Neighbouring cells split their shared faces along the same diagonal, so edges
// (and the vertices on them) are shared.
constexpr int kCount = 6;
constexpr int kCorners[kCount][4] = {
    {0, 1, 3, 7},  // x, y, z
    {0, 1, 5, 7},  // x, z, y
    {0, 2, 3, 7},  // y, x, z
    {0, 2, 6, 7},  // y, z, x
    {0, 4, 5, 7},  // z, x, y
    {0, 4, 6, 7},  // z, y, x
};

// Lattice directions by mask, in nodes: (dx, dy, dz).
constexpr int kDirection[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                  {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};

}  // namespace surfdiff::tetrahedra
