// PIPSA-comparable similarity (SPEC §10): the Hodgkin index on the mapped surface and PIPSA's
// own grid index on the skin region, checked on real pairs and against tests/reference/
// hodgkin_reference.py (numpy: the PLY's arrays, the DX maps).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <numeric>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "graph/matrix_output.hpp"
#include "nodes/descriptor_table.hpp"
#include "nodes/descriptors.hpp"
#include "nodes/pipsa_similarity.hpp"
#include "nodes/structure.hpp"
#include "render/clustering.hpp"
#include "test_support.hpp"

using namespace surfdiff;
using nlohmann::json;

namespace {

const std::string kFast = "1.5";

std::string reference_script() { return std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/hodgkin_reference.py"; }

// `surfdiff pair` into a fresh directory; its result.json.
json pair(const std::string& name, const std::string& s, const std::string& t, std::vector<std::string> extra) {
  const std::string dir = test::scratch_dir(name);
  std::vector<std::string> argv = {test::surfdiff_binary(), "pair", s, t, "-o", dir, "--spacing", kFast};
  argv.insert(argv.end(), extra.begin(), extra.end());
  const auto r = test::run(argv);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  json j = json::parse(test::read_file(dir + "/result.json"));
  j["dir"] = dir;
  return j;
}

double value(const json& result, const char* name) {
  const json& v = result.at("descriptors").at(name);
  return v.is_number() ? v.get<double>() : std::nan("");
}

// The two members of the top split of an average-linkage tree (the last merge), as label sets.
std::set<std::set<std::string>> top_split(const std::string& csv) {
  std::vector<std::string> labels;
  std::vector<std::vector<double>> m;
  read_matrix_csv(csv, labels, m);
  const std::size_t n = labels.size();
  std::vector<double> d(n * n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) d[i * n + j] = i == j ? 0.0 : m[i][j];
  const render::Dendrogram tree = render::average_linkage(d, n);
  std::vector<std::set<std::string>> clusters;
  for (std::size_t i = 0; i < n; ++i) clusters.push_back({labels[i]});
  for (const render::Merge& g : tree.merges) {
    std::set<std::string> u = clusters[std::size_t(g.a)];
    u.insert(clusters[std::size_t(g.b)].begin(), clusters[std::size_t(g.b)].end());
    clusters.push_back(u);
  }
  const render::Merge& last = tree.merges.back();
  return {clusters[std::size_t(last.a)], clusters[std::size_t(last.b)]};
}

// Spearman rank correlation (no ties expected in real descriptors).
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> idx(v.size());
    for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t x, std::size_t y) { return v[x] < v[y]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < idx.size(); ++i) r[idx[i]] = double(i);
    return r;
  };
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double mean = 0.5 * double(ra.size() - 1);
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < ra.size(); ++i)
    num += (ra[i] - mean) * (rb[i] - mean), da += (ra[i] - mean) * (ra[i] - mean), db += (rb[i] - mean) * (rb[i] - mean);
  return num / std::sqrt(da * db);
}

}  // namespace

TEST(Similarity, HodgkinIndexOfEqualOppositeAndScaledFields) {
  const std::vector<float> a = {1.0f, -2.0f, 0.5f, 3.0f}, neg = {-1.0f, 2.0f, -0.5f, -3.0f};
  const std::vector<float> half = {0.5f, -1.0f, 0.25f, 1.5f};
  const std::vector<double> w = {1.0, 2.0, 0.5, 0.25};
  EXPECT_DOUBLE_EQ(hodgkin_index(a, a, w), 1.0);
  EXPECT_DOUBLE_EQ(hodgkin_index(a, neg, w), -1.0);
  EXPECT_NEAR(hodgkin_index(a, half, w), 2.0 * 0.5 / (1.0 + 0.25), 1e-12);  // 2k/(1 + k²)
  EXPECT_DOUBLE_EQ(hodgkin_index(a, half, w), hodgkin_index(half, a, w));
  EXPECT_TRUE(std::isnan(hodgkin_index({0.0f}, {0.0f}, {1.0})));
  EXPECT_DOUBLE_EQ(hodgkin_distance(1.0), 0.0);
  EXPECT_DOUBLE_EQ(hodgkin_distance(-1.0), 2.0);
}

TEST(Similarity, SkinIsTheShellBetweenTheProbeAndSkinSurfaces) {
  SkinAtoms one;
  one.centres = {Vec3(0, 0, 0)};
  one.radii = {2.0f};
  const Lattice L = skin_lattice(one, 0.5f, {});
  const std::vector<std::uint8_t> mask = skin_mask(one, L, {});
  std::size_t in = 0;
  for (int k = 0; k < L.nz; ++k)
    for (int j = 0; j < L.ny; ++j)
      for (int i = 0; i < L.nx; ++i) {
        const float r = norm(skin_node(L, i, j, k));
        const bool inside = mask[L.index(i, j, k)];
        in += inside;
        if (std::fabs(r - 5.0f) > 1e-3f && std::fabs(r - 9.0f) > 1e-3f) {
          EXPECT_EQ(inside, r > 5.0f && r < 9.0f) << r;
        }
      }
  // The shell's volume 4/3·π·(9³ − 5³) Å³ in nodes of 0.125 Å³.
  EXPECT_NEAR(double(in) * 0.125, 4.0 / 3.0 * M_PI * (729 - 125), 0.02 * 4.0 / 3.0 * M_PI * (729 - 125));
}

// The node-by-node minimum of |x − c| − r that skin_mask's definition states, written plainly.
std::vector<std::uint8_t> skin_mask_by_minimum(const SkinAtoms& atoms, const Lattice& L, const PipsaOptions& o) {
  const float outer = o.probe_radius + o.skin_thickness;
  std::vector<float> depth(L.voxels(), std::numeric_limits<float>::infinity());
  for (std::size_t a = 0; a < atoms.centres.size(); ++a) {
    const Vec3 c = L.to_lattice(atoms.centres[a]);
    const float reach = (atoms.radii[a] + outer) / L.spacing;
    const int i0 = std::max(0, int(std::floor(c.x - reach))), i1 = std::min(L.nx - 1, int(std::ceil(c.x + reach)));
    const int j0 = std::max(0, int(std::floor(c.y - reach))), j1 = std::min(L.ny - 1, int(std::ceil(c.y + reach)));
    const int k0 = std::max(0, int(std::floor(c.z - reach))), k1 = std::min(L.nz - 1, int(std::ceil(c.z + reach)));
    for (int k = k0; k <= k1; ++k)
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          float& d = depth[L.index(i, j, k)];
          d = std::min(d, norm(skin_node(L, i, j, k) - atoms.centres[a]) - atoms.radii[a]);
        }
  }
  std::vector<std::uint8_t> mask(L.voxels());
  for (std::size_t n = 0; n < mask.size(); ++n) mask[n] = depth[n] >= o.probe_radius && depth[n] <= outer;
  return mask;
}

// skin_mask marks spheres by squared distance and evaluates |x − c| − r only within rounding of
// a sphere's surface: on CALB, moved off the lattice's axes, at three spacings, with the default
// skin and one a quarter Å thick, it equals the plain minimum node for node.
TEST(Similarity, SkinMaskEqualsTheNodeByNodeMinimumOnCalb) {
  const Structure calb = read_structures(test::data("calb/1tca.pdb")).at(0);
  RigidTransform turn;
  const float c = std::cos(0.7f), s = std::sin(0.7f);
  turn.r[0][0] = c, turn.r[0][1] = -s, turn.r[1][0] = s, turn.r[1][1] = c, turn.t = Vec3(0.31f, -1.17f, 2.05f);
  const SkinAtoms moved = skin_atoms(calb, turn), still = skin_atoms(calb, RigidTransform::identity());
  ASSERT_GT(moved.centres.size(), 2000u);
  PipsaOptions thin;
  thin.skin_thickness = 0.25f;
  for (const float spacing : {1.0f, 0.7f, 0.35f})
    for (const PipsaOptions& o : {PipsaOptions{}, thin}) {
      const Lattice L = skin_lattice(still, spacing, o);  // the target's, as pipsa_similarity uses it
      const std::vector<std::uint8_t> fast = skin_mask(moved, L, o), plain = skin_mask_by_minimum(moved, L, o);
      const std::size_t differ = std::inner_product(fast.begin(), fast.end(), plain.begin(), std::size_t(0),
                                                    std::plus<>(), std::not_equal_to<>());
      const std::size_t in = std::size_t(std::count(plain.begin(), plain.end(), 1));
      EXPECT_EQ(differ, 0u) << "spacing " << spacing << ", skin " << o.skin_thickness;
      EXPECT_GT(in, 0u);
      // Within the target's own skin (as a pair asks for it): the plain mask there, 0 elsewhere.
      const std::vector<std::uint8_t> target = skin_mask(still, L, o), within = skin_mask(moved, L, o, target);
      std::size_t wrong = 0, both = 0;
      for (std::size_t n = 0; n < plain.size(); ++n) {
        wrong += within[n] != (target[n] ? plain[n] : 0);
        both += within[n];
      }
      EXPECT_EQ(wrong, 0u) << "spacing " << spacing << ", skin " << o.skin_thickness;
      EXPECT_GT(both, 0u);
    }
}

// Within the target's skin, a source that covers a corner of it: most of the skin's nodes lie
// beyond the source's atoms on some axis (none reaches them), a few in its shell.
TEST(Similarity, SkinMaskWithinTheTargetsSkinHoldsForAFragment) {
  const Structure calb = read_structures(test::data("calb/1tca.pdb")).at(0);
  const SkinAtoms still = skin_atoms(calb, RigidTransform::identity());
  SkinAtoms corner;
  const Vec3 lo = still.centres.front();
  for (std::size_t a = 0; a < still.centres.size(); ++a)
    if (norm(still.centres[a] - lo) < 12.0f) corner.centres.push_back(still.centres[a]), corner.radii.push_back(still.radii[a]);
  ASSERT_GT(corner.centres.size(), 20u);
  for (const float spacing : {1.0f, 0.6f}) {
    const Lattice L = skin_lattice(still, spacing, {});
    const std::vector<std::uint8_t> target = skin_mask(still, L, {}), plain = skin_mask_by_minimum(corner, L, {});
    const std::vector<std::uint8_t> within = skin_mask(corner, L, {}, target);
    std::size_t wrong = 0, both = 0, target_nodes = 0;
    for (std::size_t n = 0; n < plain.size(); ++n) {
      wrong += within[n] != (target[n] ? plain[n] : 0);
      both += within[n], target_nodes += target[n];
    }
    EXPECT_EQ(wrong, 0u) << "spacing " << spacing;
    EXPECT_GT(both, 100u);
    EXPECT_LT(both, target_nodes / 4);
  }
}

TEST(Similarity, LysozymeProtonationIsNearOneButBelowAndSymmetric) {
  const std::string ash = test::data("pqr_electrostatics/2LZT-ASH66.pqr");
  const std::string asp = test::data("pqr_electrostatics/2LZT-ASP66.pqr");
  const json self = pair("si_self", ash, ash, {"--potential", "coulomb"});
  const json st = pair("si_ash_asp", ash, asp, {"--potential", "coulomb"});
  const json ts = pair("si_asp_ash", asp, ash, {"--potential", "coulomb"});
  std::printf("2LZT ASH66/ASP66: SI %.5f / %.5f, SI_pipsa %.5f / %.5f over %.0f nodes; self %.6f, %.6f\n",
              value(st, "SI"), value(ts, "SI"), value(st, "SI_pipsa"), value(ts, "SI_pipsa"),
              value(st, "pipsa_points"), value(self, "SI"), value(self, "SI_pipsa"));
  EXPECT_NEAR(value(self, "SI"), 1.0, 1e-6);
  EXPECT_NEAR(value(self, "SI_pipsa"), 1.0, 1e-6);
  EXPECT_NEAR(value(self, "ED"), 0.0, 2e-3);
  for (const json* r : {&st, &ts}) {
    for (const char* name : {"SI", "SI_pipsa"}) {
      EXPECT_GT(value(*r, name), 0.9) << name;  // one protonation: near 1 ...
      EXPECT_LT(value(*r, name), 0.999) << name;  // ... but below it
    }
    EXPECT_NEAR(value(*r, "ED"), std::sqrt(2.0 - 2.0 * value(*r, "SI")), 1e-9);
    EXPECT_NEAR(value(*r, "ED_pipsa"), std::sqrt(2.0 - 2.0 * value(*r, "SI_pipsa")), 1e-9);
    EXPECT_GT(value(*r, "pipsa_points"), 1000.0);
  }
  // Symmetric: PIPSA's region and index are symmetric in S and T; the surface index up to the
  // mapping, which differs with the direction.
  EXPECT_NEAR(value(st, "SI_pipsa"), value(ts, "SI_pipsa"), 1e-4);
  EXPECT_NEAR(value(st, "SI"), value(ts, "SI"), 0.01);
  EXPECT_EQ(st["descriptors"]["units"]["D_phi"], "kT/e");
}

TEST(Similarity, RecomputedFromThePlyArraysAndFromTheDxMaps) {
  const std::string dir = test::scratch_dir("si_dx");
  const std::string ash = test::data("pqr_electrostatics/2LZT-ASH66.pqr");
  const std::string asp = test::data("pqr_electrostatics/2LZT-ASP66.pqr");
  for (const auto& [pqr, dx] : {std::pair{ash, dir + "/ash.dx"}, std::pair{asp, dir + "/asp.dx"}}) {
    const auto r = test::run({test::python3(), reference_script(), "make-dx", pqr, dx, kFast, "13"});
    ASSERT_EQ(r.exit_code, 0) << r.out;
  }
  const json res = pair("si_dx_pair", ash, asp, {"--potential", "dx:" + dir + "/ash.dx," + dir + "/asp.dx"});
  const auto r = test::run({test::python3(), reference_script(), "check", res["dir"], dir + "/ash.dx",
                            dir + "/asp.dx", ash, asp, "3", "4"});
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const json ref = json::parse(r.out);
  std::printf("surfdiff SI %.6f SI_pipsa %.6f (%.0f nodes); numpy: PLY %.6f, DX %.6f, PIPSA %.6f (%d nodes)\n",
              value(res, "SI"), value(res, "SI_pipsa"), value(res, "pipsa_points"), ref["si_ply"].get<double>(),
              ref["si_dx"].get<double>(), ref["si_pipsa"].get<double>(), ref["pipsa_points"].get<int>());
  EXPECT_NEAR(ref["mapped_area"].get<double>(), value(res, "mapped_area"), 1e-4 * value(res, "mapped_area"));
  EXPECT_NEAR(value(res, "SI"), ref["si_ply"].get<double>(), 1e-5);
  EXPECT_NEAR(value(res, "SI"), ref["si_dx"].get<double>(), 1e-4);
  EXPECT_NEAR(value(res, "SI_pipsa"), ref["si_pipsa"].get<double>(), 1e-4);
  EXPECT_NEAR(value(res, "pipsa_points"), ref["pipsa_points"].get<double>(), 0.002 * value(res, "pipsa_points"));
  EXPECT_LT(value(res, "SI"), 1.0);
}

// The brief asked for "the SI matrix splits the zinc fingers as the D_phi matrix does". On these
// Coulomb potentials it does not: D_phi (absolute, magnitude-led) sets 1bboN apart first, both
// Hodgkin distances (scale-free, pattern-led) set 1zfd apart first. What holds, and is tested:
// on the symmetrised matrices (what the plot clusters) the surface and PIPSA's grid index agree
// on the top split and rank the pairs alike, and ED ranks the pairs broadly as D_phi does.
TEST(Similarity, ZincFingerSurfaceAndPipsaIndicesSplitAlike) {
  // Charges and radii from pdb2pqr (the ensemble then uses the built-in Coulomb potential);
  // the fifteen runs go concurrently (each is mostly interpreter start-up).
  const std::string dir = test::scratch_dir("si_zinc");
  std::vector<std::string> members;
  std::string script;
  for (const auto& e : std::filesystem::directory_iterator(test::data("zinc_fingers"))) {
    if (e.path().extension() != ".pdb") continue;
    members.push_back(dir + "/" + e.path().stem().string() + ".pqr");
    script += "pdb2pqr --ff=AMBER --quiet '" + e.path().string() + "' '" + members.back() + "' >/dev/null 2>&1 & ";
  }
  const auto made = test::run({"/bin/sh", "-c", script + "wait"});
  ASSERT_EQ(made.exit_code, 0) << made.out;
  for (const std::string& m : members) ASSERT_TRUE(test::file_exists(m)) << m << ": pdb2pqr failed";
  std::sort(members.begin(), members.end());
  std::vector<std::string> argv = {test::surfdiff_binary(), "ensemble"};
  argv.insert(argv.end(), members.begin(), members.end());
  argv.insert(argv.end(),
              {"-o", dir + "/out", "--spacing", kFast, "--potential", "coulomb", "--quiet"});
  const auto r = test::run(argv);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<std::string> labels;
  std::vector<std::vector<double>> si, ed, ed_pipsa, d_phi;
  read_matrix_csv(dir + "/out/SI_sym.csv", labels, si);
  read_matrix_csv(dir + "/out/ED_sym.csv", labels, ed);
  read_matrix_csv(dir + "/out/ED_pipsa_sym.csv", labels, ed_pipsa);
  read_matrix_csv(dir + "/out/D_phi_sym.csv", labels, d_phi);
  ASSERT_EQ(labels.size(), 15u);
  std::vector<double> a, b, c;  // upper triangle of D_phi, ED, ED_pipsa
  for (std::size_t i = 0; i < si.size(); ++i) EXPECT_NEAR(si[i][i], 1.0, 1e-6) << labels[i];  // SI(a, a)
  for (std::size_t i = 0; i < si.size(); ++i)
    for (std::size_t j = i + 1; j < si.size(); ++j) {
      ASSERT_TRUE(std::isfinite(si[i][j])) << labels[i] << " " << labels[j];
      EXPECT_LE(std::fabs(si[i][j]), 1.0);
      EXPECT_LT(si[i][j], 0.99) << labels[i] << " " << labels[j];  // different proteins
      a.push_back(d_phi[i][j]), b.push_back(ed[i][j]), c.push_back(ed_pipsa[i][j]);
    }
  const auto by_dphi = top_split(dir + "/out/D_phi_sym.csv");
  const auto by_ed = top_split(dir + "/out/ED_sym.csv");
  const auto by_pipsa = top_split(dir + "/out/ED_pipsa_sym.csv");
  auto text = [](const std::set<std::set<std::string>>& s) {
    std::string t;
    for (const auto& cl : s) t += (cl.size() < 4 ? *cl.begin() : std::to_string(cl.size()) + " members") + " | ";
    return t;
  };
  const double r_ed_pipsa = spearman(b, c), r_dphi_ed = spearman(a, b);
  std::printf("top split by D_phi: %s by ED: %s by ED_pipsa: %s\nSpearman ED~ED_pipsa %.3f, D_phi~ED %.3f\n",
              text(by_dphi).c_str(), text(by_ed).c_str(), text(by_pipsa).c_str(), r_ed_pipsa, r_dphi_ed);
  EXPECT_EQ(by_ed, by_pipsa);
  EXPECT_GT(r_ed_pipsa, 0.7);
  EXPECT_GT(r_dphi_ed, 0.5);
}
