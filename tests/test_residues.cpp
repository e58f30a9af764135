// Where the differences lie: the nearest-residue assignment, residues.csv, the annotated PDB and
// ChimeraX attribute files of a pair, and the member × residue tables of an ensemble against one
// member; on 2LZT ASH66/ASP66, adenylate kinase open → closed and zinc fingers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <sstream>

#include "nodes/nearest_residue.hpp"
#include "nodes/structure.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f(1);
  for (char c : line) {
    if (c == ',') f.emplace_back();
    else f.back() += c;
  }
  return f;
}

// residues.csv rows of one side as column name → text.
std::vector<std::map<std::string, std::string>> residue_rows(const std::string& path, const std::string& side) {
  const std::vector<std::string> lines = test::lines_of(test::read_file(path));
  const std::vector<std::string> head = split(lines.at(0));
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = split(lines[i]);
    EXPECT_EQ(f.size(), head.size()) << lines[i];
    if (f[0] != side) continue;
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < head.size() && k < f.size(); ++k) row[head[k]] = f[k];
    rows.push_back(row);
  }
  return rows;
}

double num(const std::map<std::string, std::string>& row, const std::string& key) {
  const std::string& s = row.at(key);
  return s.empty() ? std::nan("") : std::stod(s);
}

// Residue numbers ordered by a column, largest first (rows without a value left out).
std::vector<int> ranked(const std::vector<std::map<std::string, std::string>>& rows, const std::string& key) {
  std::vector<std::pair<double, int>> v;
  for (const auto& r : rows)
    if (std::isfinite(num(r, key))) v.push_back({num(r, key), std::stoi(r.at("resnum"))});
  std::sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<int> out;
  for (const auto& p : v) out.push_back(p.second);
  return out;
}

std::string pair_dir(const std::string& name, const std::string& s, const std::string& t, std::vector<std::string> extra) {
  const std::string dir = test::scratch_dir(name);
  std::vector<std::string> argv = {test::surfdiff_binary(), "pair", s, t, "-o", dir, "--spacing", "1.5"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const auto r = test::run(argv);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return dir;
}

}  // namespace

TEST(Residues, NearestResidueAgreesWithBruteForce) {
  const Structure s = read_structures(test::data("pqr_electrostatics/2LZT-ASP66.pqr")).at(0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-20.0f, 60.0f);
  std::vector<Vec3> points(3000);
  for (Vec3& p : points) p = Vec3(u(rng), u(rng), u(rng));
  points.push_back(s.atoms[100].position);  // on an atom
  const ResidueAssignment a = nearest_residues(s, points);
  ASSERT_EQ(a.point_residue.size(), points.size());
  EXPECT_EQ(a.residues.size(), 129u);  // hen egg-white lysozyme
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::size_t best = 0;
    float best_d = 1e30f;
    for (std::size_t k = 0; k < s.atoms.size(); ++k) {
      const float d = norm(s.atoms[k].position - points[i]);
      if (d < best_d) best_d = d, best = k;
    }
    const ResidueId& got = a.residues[std::size_t(a.point_residue[i])];
    const float got_d = [&] {
      float m = 1e30f;
      for (std::size_t k = 0; k < s.atoms.size(); ++k)
        if (a.atom_residue[k] == a.point_residue[i]) m = std::min(m, norm(s.atoms[k].position - points[i]));
      return m;
    }();
    // The same residue, or (a tie in float) one with an atom exactly as near.
    if (got.seqid != s.atoms[best].seqid) {
      EXPECT_FLOAT_EQ(got_d, best_d) << i;
    }
  }
  EXPECT_EQ(a.residues[std::size_t(a.point_residue.back())].seqid, s.atoms[100].seqid);
}

// Exact ties: atoms at the same position in different residues, each in a cell row of its
// own and in one cell; the point is given to the atom of lowest index, whatever the order in
// which the search meets them (a guess from the previous point, or a fresh search).
TEST(Residues, NearestResidueTiesGoToTheLowerAtomIndex) {
  Structure s;
  s.path = "ties";
  auto atom = [&](Vec3 p, int seqid) {
    Atom a;
    a.position = p, a.seqid = seqid, a.residue = "GLY", a.chain = "A", a.element = "C";
    s.atoms.push_back(a);
  };
  atom({20, 0, 0}, 1);   // far: the first point's search starts here
  atom({0, 0, 0}, 2);
  atom({0, 0, 0}, 3);    // the same place as atom 1, a higher index
  atom({0, 9, 0}, 4);
  atom({0, -9, 0}, 5);
  const std::vector<Vec3> points = {{19, 0, 0}, {0, 0, 1.5f}, {0, 0, -1.5f}, {1, 1, 1}, {0, 4.5f, 0}};
  const ResidueAssignment a = nearest_residues(s, points);
  std::vector<int> seqid;
  for (int r : a.point_residue) seqid.push_back(a.residues[std::size_t(r)].seqid);
  // {0, 4.5, 0} is as far from atoms 1/2 as from atom 3: 4.5 Å each; the lowest index wins.
  EXPECT_EQ(seqid, (std::vector<int>{1, 2, 2, 2, 2}));
  for (float cell : {1.0f, 3.0f, 50.0f}) EXPECT_EQ(nearest_residues(s, points, cell).point_residue, a.point_residue);
}

// Points in runs of neighbours, as a surface's vertices come (each one's search starts from the
// previous point's atom): 2.5 Å off every atom in file order, and a second time over; the atom
// found is the brute-force nearest, ties to the lower index. Given the assignment of the first
// half, the second half is searched alone and the whole equals one search.
TEST(Residues, NearestResidueOfNeighbouringPointsAndOfAKnownPrefix) {
  const Structure s = read_structures(test::data("pqr_electrostatics/2LZT-ASP66.pqr")).at(0);
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<Vec3> points;
  for (const Atom& a : s.atoms) {
    const Vec3 d(n(rng), n(rng), n(rng));
    points.push_back(a.position + d * (2.5f / norm(d)));
  }
  points.insert(points.end(), points.begin(), points.end());
  const ResidueAssignment a = nearest_residues(s, points);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::size_t best = 0;
    float best_d2 = 1e30f;
    for (std::size_t k = 0; k < s.atoms.size(); ++k) {
      const Vec3 d = s.atoms[k].position - points[i];
      if (dot(d, d) < best_d2) best_d2 = dot(d, d), best = k;
    }
    wrong += a.point_residue[i] != a.atom_residue[best];
  }
  EXPECT_EQ(wrong, 0u);
  const std::vector<Vec3> first_half(points.begin(), points.begin() + std::ptrdiff_t(points.size() / 2));
  const ResidueAssignment known = nearest_residues(s, first_half);
  EXPECT_EQ(nearest_residues(s, points, known).point_residue, a.point_residue);
  const Structure other = read_structures(test::data("pqr_electrostatics/1d7h-min.pqr")).at(0);
  EXPECT_THROW(nearest_residues(other, points, known), std::invalid_argument);
}

TEST(Residues, LysozymeResidue66RanksTopThreeByDphiInEveryOutput) {
  const std::string dir = pair_dir("res_2lzt", test::data("pqr_electrostatics/2LZT-ASH66.pqr"),
                                   test::data("pqr_electrostatics/2LZT-ASP66.pqr"), {"--potential", "coulomb"});
  for (const char* side : {"target", "source"}) {
    const auto rows = residue_rows(dir + "/residues.csv", side);
    EXPECT_EQ(rows.size(), 129u);
    const std::vector<int> by_max = ranked(rows, "d_phi_max"), by_mean = ranked(rows, "d_phi_mean");
    std::printf("%s: top residues by max d_phi %d %d %d, by mean d_phi %d %d %d\n", side, by_max[0], by_max[1],
                by_max[2], by_mean[0], by_mean[1], by_mean[2]);
    EXPECT_NE(std::find(by_max.begin(), by_max.begin() + 3, 66), by_max.begin() + 3) << side;
    EXPECT_NE(std::find(by_mean.begin(), by_mean.begin() + 3, 66), by_mean.begin() + 3) << side;
    double area = 0;
    for (const auto& r : rows) area += num(r, "area");
    EXPECT_GT(area, 4000.0);  // lysozyme's surface, all assigned
  }
  // The annotated PDB: B-factor = the residue's max d_phi, occupancy = its mean g.
  const auto target = residue_rows(dir + "/residues.csv", "target");
  std::map<int, std::pair<double, double>> expected;
  for (const auto& r : target)
    expected[std::stoi(r.at("resnum"))] = {std::isfinite(num(r, "g_mean")) ? num(r, "g_mean") : 0.0,
                                          std::isfinite(num(r, "d_phi_max")) ? num(r, "d_phi_max") : 0.0};
  std::size_t atoms = 0;
  for (const std::string& line : test::lines_of(test::read_file(dir + "/target_residues.pdb"))) {
    if (!test::is_atom_line(line)) continue;
    ++atoms;
    const int resnum = std::stoi(line.substr(22, 4));
    EXPECT_NEAR(std::stod(line.substr(54, 6)), std::min(expected.at(resnum).first, 999.99), 0.006) << line;
    EXPECT_NEAR(std::stod(line.substr(60, 6)), std::min(expected.at(resnum).second, 999.99), 0.006) << line;
  }
  EXPECT_EQ(atoms, read_structures(test::data("pqr_electrostatics/2LZT-ASP66.pqr")).at(0).atoms.size());
  // ChimeraX: one line per residue with surface, e.g. "\t:66\t3.1".
  const std::string defattr = test::read_file(dir + "/target_d_phi_max.defattr");
  EXPECT_EQ(defattr.rfind("attribute: d_phi_max\n", 0), 0u);
  EXPECT_NE(defattr.find("\n\t:66\t"), std::string::npos) << defattr.substr(0, 200);
}

TEST(Residues, AdenylateKinaseClosingMovesTheLidAndNmpDomains) {
  const std::string dir = pair_dir("res_adk", test::data("adk/adk_open.pdb"), test::data("adk/adk_closed.pdb"), {});
  for (const char* side : {"target", "source"}) {
    const std::vector<int> top = ranked(residue_rows(dir + "/residues.csv", side), "g_mean");
    ASSERT_GE(top.size(), 20u);
    int in_domains = 0;
    std::string list;
    for (std::size_t i = 0; i < 20; ++i) {
      in_domains += (top[i] >= 122 && top[i] <= 159) || (top[i] >= 30 && top[i] <= 59);
      list += std::to_string(top[i]) + " ";
    }
    std::printf("ADK %s: top 20 by mean g: %s(%d in LID/NMP)\n", side, list.c_str(), in_domains);
    EXPECT_GE(in_domains, 15) << side;
  }
  // No potential: the B-factor holds max g and there is no d_phi attribute file.
  EXPECT_NE(test::read_file(dir + "/target_residues.pdb").find("max g (A); no potential"), std::string::npos);
  EXPECT_FALSE(test::file_exists(dir + "/target_d_phi_max.defattr"));
  EXPECT_TRUE(test::file_exists(dir + "/target_g_mean.defattr"));
}

TEST(Residues, EnsembleAgainstOneMemberWritesMemberByResidueTables) {
  const std::string dir = test::scratch_dir("res_against") + "/out";
  const std::string zf = test::data("zinc_fingers");
  const auto r = test::run({test::surfdiff_binary(), "ensemble", zf + "/1zaa1.pdb", zf + "/1zaa2.pdb", zf + "/1zaa3.pdb",
                            "-o", dir, "--spacing", "1.5", "--pairs", "against=1", "--save-pairs", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::vector<std::string> table = test::lines_of(test::read_file(dir + "/residues/g_mean.csv"));
  ASSERT_EQ(table.size(), 4u);  // header and three members
  const std::vector<std::string> head = split(table[0]);
  const Structure reference = read_structures(zf + "/1zaa2.pdb").at(0);
  // Columns: the reference's residues, as "chain:number name".
  std::vector<std::string> residues;
  for (const Atom& a : reference.atoms) {
    const std::string l = (a.chain.empty() ? "" : a.chain + ":") + std::to_string(a.seqid) + " " + a.residue;
    if (residues.empty() || residues.back() != l) residues.push_back(l);
  }
  ASSERT_EQ(head.size(), residues.size() + 1);
  for (std::size_t k = 0; k < residues.size(); ++k) EXPECT_EQ(head[k + 1], residues[k]);
  // Each row is that member's pair onto the reference; the reference has no pair of its own
  // (against=M plans S → M for S ≠ M), so its row is empty.
  for (std::size_t m = 0; m < 3; ++m) {
    const std::vector<std::string> row = split(table[m + 1]);
    ASSERT_EQ(row.size(), residues.size() + 1);
    if (m == 1) {
      for (std::size_t k = 1; k < row.size(); ++k) EXPECT_TRUE(row[k].empty()) << residues[k - 1];
      continue;
    }
    const auto pair_rows = residue_rows(dir + "/pairs/" + std::to_string(m) + "_1/residues.csv", "target");
    ASSERT_EQ(pair_rows.size(), residues.size());
    double worst = 0;
    for (std::size_t k = 0; k < residues.size(); ++k) {
      const double want = num(pair_rows[k], "g_mean");
      if (!std::isfinite(want)) {
        EXPECT_TRUE(row[k + 1].empty());
        continue;
      }
      EXPECT_NEAR(std::stod(row[k + 1]), want, 1e-5 * (1 + want)) << m << " " << residues[k];
      worst = std::max(worst, want);
    }
    EXPECT_GT(worst, 0.5);  // different fingers: some residue moves
  }
  for (const char* stat : {"area", "d_phi_mean", "d_phi_max", "d_sign_mean", "g_max"})
    EXPECT_TRUE(test::file_exists(dir + "/residues/" + std::string(stat) + ".csv")) << stat;
}
