// Rigid alignment (SPEC §2): Kabsch superposition of the source onto the target on matched atoms.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "nodes/residue_matching.hpp"  // for ResidueMatchingOptions, ChainPairing
#include "nodes/structure.hpp"         // for Structure
#include "nodes/vec3.hpp"              // for Vec3

namespace surfdiff {

// x -> r x + t (a proper rotation, det r = +1, then a translation in Å).
struct RigidTransform {
  float r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  Vec3 t;

  Vec3 apply(const Vec3& p) const;
  Vec3 apply_inverse(const Vec3& p) const;  // r^T (p - t)
  RigidTransform inverse() const;
  static RigidTransform identity() { return {}; }
};

// (a * b).apply(p) == a.apply(b.apply(p)).
RigidTransform operator*(const RigidTransform& a, const RigidTransform& b);

// Which atoms of matched residues drive the superposition.
enum class AlignmentAtoms {
  Backbone,  // N, CA, C, O (default)
  CA,        // alpha carbons only
  Heavy      // all non-hydrogen atoms present in both (backbone and CB where residues differ)
};

// "backbone", "ca" or "heavy" (case-insensitive); anything else is an InputError naming option.
AlignmentAtoms parse_alignment_atoms(const std::string& text, const std::string& option = "--align-atoms");
const char* to_string(AlignmentAtoms atoms);

struct AlignmentOptions {
  AlignmentAtoms atoms = AlignmentAtoms::Backbone;
  ResidueMatchingOptions matching;
};

struct Alignment {
  RigidTransform source_to_target;
  double rmsd = 0;            // Å, over the matched atoms after superposition
  int matched_atoms = 0;
  int matched_residues = 0;
  bool by_sequence = false;   // some chain pair was matched by sequence alignment
  std::vector<std::pair<int, int>> atom_pairs;  // indices into source.atoms, target.atoms
  std::vector<ChainPairing> chains;
};

// The proper rotation and translation minimising the RMSD of source[i] onto target[i]
// (Kabsch, SVD in double; a reflection is turned into the best proper rotation). Requires
// equal sizes of at least 3; the RMSD after superposition goes to *rmsd when given.
RigidTransform kabsch(const std::vector<Vec3>& source, const std::vector<Vec3>& target, double* rmsd = nullptr);

// Matches residues (numbering or sequence), then atoms by canonical name, then superposes.
// Fewer than 3 matched atoms: InputError naming both files.
Alignment align(const Structure& source, const Structure& target, const AlignmentOptions& options = {});

// A copy of s with every atom moved by x.
Structure transformed(const Structure& s, const RigidTransform& x);

}  // namespace surfdiff
