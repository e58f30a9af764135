// Work over many points in parts run at once as TBB tasks, so that one pair's measure spreads
// over the cores: the nearest residues of surface points, and an attribute's samples. Each
// point's result is its own (a residue search only starts from the previous point's atom; an
// attribute is a function of the point), so the results are those of one call over all points,
// bit for bit, whoever ran which part.
#pragma once

#include <cstddef>
#include <vector>

#include "nodes/attribute_sampling.hpp"
#include "nodes/nearest_residue.hpp"

namespace surfdiff {

// nearest_residues(s, points) in `parts` parts (at least one).
ResidueAssignment nearest_residues_in_parts(const Structure& s, const std::vector<Vec3>& points,
                                            std::size_t parts = 2);

// An attribute that samples `inner` in parts of at least `min_points` points, up to `parts` of
// them: what nodes' functions are given where they sample a potential (the Coulomb sum over
// lysozyme's 1961 charges takes 0.65 µs a point, and PIPSA's index samples both members at
// some 40k nodes).
class AttributeInParts final : public ScalarAttribute {
 public:
  explicit AttributeInParts(const ScalarAttribute& inner, std::size_t parts = 4, std::size_t min_points = 4096)
      : inner_(inner), parts_(parts), min_points_(min_points) {}
  std::string name() const override { return inner_.name(); }
  std::string unit() const override { return inner_.unit(); }
  void sample(const std::vector<Vec3>& points, std::vector<float>& out) const override;

 private:
  const ScalarAttribute& inner_;
  std::size_t parts_, min_points_;
};

}  // namespace surfdiff
