// graph/point_parts: work over many points split into parts run at once gives the results of
// one call over all points, bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "graph/point_parts.hpp"
#include "nodes/error.hpp"
#include "nodes/structure.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

// Points scattered over a structure's box widened by 4 Å (inside, on and off its surface).
std::vector<Vec3> points_about(const Structure& s, std::size_t count) {
  Vec3 lo = s.atoms.front().position, hi = lo;
  for (const Atom& a : s.atoms)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], a.position[d]), hi[d] = std::max(hi[d], a.position[d]);
  std::mt19937 random(7);
  std::vector<Vec3> p(count);
  for (Vec3& q : p)
    for (int d = 0; d < 3; ++d) q[d] = std::uniform_real_distribution<float>(lo[d] - 4, hi[d] + 4)(random);
  return p;
}

// An attribute that answers one value short.
class ShortAttribute final : public ScalarAttribute {
 public:
  std::string name() const override { return "short"; }
  std::string unit() const override { return "1"; }
  void sample(const std::vector<Vec3>& points, std::vector<float>& out) const override {
    out.assign(points.empty() ? 0 : points.size() - 1, 1.0f);
  }
};

}  // namespace

TEST(PointParts, NearestResiduesInPartsAreThoseOfOneSearch) {
  const Structure calb = read_structures(test::data("calb/1tca.pdb")).at(0);
  const std::vector<Vec3> points = points_about(calb, 20000);
  const ResidueAssignment one = nearest_residues(calb, points);
  for (std::size_t parts : {1, 2, 3, 7}) {
    const ResidueAssignment split = nearest_residues_in_parts(calb, points, parts);
    EXPECT_EQ(split.point_residue, one.point_residue) << parts << " parts";
    EXPECT_EQ(split.atom_residue, one.atom_residue);
    EXPECT_EQ(split.residues.size(), one.residues.size());
  }
  EXPECT_TRUE(nearest_residues_in_parts(calb, {}, 2).point_residue.empty());
}

TEST(PointParts, AnAttributeInPartsSamplesAsTheAttributeDoes) {
  const Structure lzt = read_structures(test::data("pqr_electrostatics/2LZT-ASH66.pqr")).at(0);
  const auto coulomb = coulomb_attribute(lzt);
  const std::vector<Vec3> points = points_about(lzt, 9001);
  std::vector<float> one, split;
  coulomb->sample(points, one);
  AttributeInParts(*coulomb, 5, 1000).sample(points, split);
  ASSERT_EQ(split.size(), one.size());
  EXPECT_EQ(std::memcmp(split.data(), one.data(), one.size() * sizeof(float)), 0);
  EXPECT_EQ(AttributeInParts(*coulomb).name(), coulomb->name());
  // An attribute that miscounts in a part is reported as one that miscounts.
  const ShortAttribute short_one;
  EXPECT_THROW(sample_all(AttributeInParts(short_one, 3, 10), points, "short.pqr"), InputError);
}
