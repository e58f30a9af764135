// Which residue each surface point belongs to: the residue of its nearest atom (SPEC §10).
#pragma once

#include <string>
#include <vector>

#include "nodes/structure.hpp"

namespace surfdiff {

// A residue as a biochemist names it: chain, number, insertion code, name.
struct ResidueId {
  std::string chain;
  int seqid = 0;
  char icode = ' ';
  std::string name;
  bool operator==(const ResidueId& o) const { return chain == o.chain && seqid == o.seqid && icode == o.icode; }
  std::string label() const;  // "A:66 ASP" ("66 ASP" without a chain; "A:52A GLY" with an icode)
};

struct ResidueAssignment {
  std::vector<ResidueId> residues;   // the structure's residues in file order (those with atoms)
  std::vector<int> atom_residue;     // per atom of the structure: index into residues
  std::vector<int> point_residue;    // per point: the residue of its nearest atom
};

// The nearest atom of each point, found through a uniform grid of cell_size Å over the atoms
// (the search widens ring by ring until no unvisited cell can hold a nearer atom); ties go to
// the lower atom index, so the answer does not depend on the order of the search. Hydrogens
// take part like any other atom. Throws InputError(s.path) for a structure without atoms.
ResidueAssignment nearest_residues(const Structure& s, const std::vector<Vec3>& points, float cell_size = 4.0f);
// The same, given `known`, an assignment made on s for points that are the first of these (the
// same positions, e.g. a mesh's vertices before subdivision added more): only the rest are
// searched.
ResidueAssignment nearest_residues(const Structure& s, const std::vector<Vec3>& points,
                                   const ResidueAssignment& known, float cell_size = 4.0f);

}  // namespace surfdiff
