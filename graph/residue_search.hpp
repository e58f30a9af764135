// The nearest residues of many surface points on all cores: nearest_residues (nodes/) over
// parts of the points, as TBB tasks. Each point's nearest atom is its own (a part's search only
// starts from its previous point's), so the assignment is nearest_residues' whoever ran what.
#pragma once

#include <cstddef>
#include <vector>

#include "nodes/nearest_residue.hpp"

namespace surfdiff {

// nearest_residues(s, points) in `parts` parts (at least one) run at once.
ResidueAssignment nearest_residues_in_parts(const Structure& s, const std::vector<Vec3>& points,
                                            std::size_t parts = 2);

}  // namespace surfdiff
