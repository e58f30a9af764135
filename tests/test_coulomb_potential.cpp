// Coulomb potential with ε = 4r: analytic single charge, superposition, signs, units, clamp.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "nodes/coulomb_potential.hpp"
#include "nodes/error.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

// Physical constants (CODATA 2018, exact SI definitions) to derive the code's constants independently.
constexpr double kElementaryCharge = 1.602176634e-19;  // C
constexpr double kVacuumPermittivity = 8.8541878128e-12;  // F/m
constexpr double kAvogadro = 6.02214076e23;            // 1/mol
constexpr double kBoltzmann = 1.380649e-23;            // J/K
constexpr double kJoulePerKcal = 4184.0;
constexpr double kPi = 3.14159265358979323846;

// kT at 298.15 K in kcal/mol, from k_B and N_A.
double kT_kcal() { return kBoltzmann * kAvogadro * 298.15 / kJoulePerKcal; }
// e²/(4π ε₀ · 1 Å) in kcal/mol.
double coulomb_kcal_angstrom() {
  return kElementaryCharge * kElementaryCharge / (4 * kPi * kVacuumPermittivity * 1e-10) * kAvogadro / kJoulePerKcal;
}

Atom charge_at(const Vec3& p, float q) {
  Atom a;
  a.position = p;
  a.charge = q;
  a.radius = 1.5f;
  a.name = "X";
  a.element = "C";
  return a;
}

// Reads the atoms of a PQR file (whitespace fields: ... x y z q r) for a test with real charges.
std::vector<Atom> pqr_atoms(const std::string& path) {
  std::vector<Atom> atoms;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("ATOM", 0) != 0 && line.rfind("HETATM", 0) != 0) continue;
    std::istringstream w(line);
    std::vector<std::string> t;
    for (std::string s; w >> s;) t.push_back(s);
    const std::size_t n = t.size();
    Atom a = charge_at(Vec3(std::stof(t[n - 5]), std::stof(t[n - 4]), std::stof(t[n - 3])), std::stof(t[n - 2]));
    a.radius = std::stof(t[n - 1]);
    atoms.push_back(a);
  }
  return atoms;
}

}  // namespace

TEST(CoulombPotential, ConstantsMatchSiDerivation) {
  EXPECT_NEAR(kCoulombKcalAngstrom, coulomb_kcal_angstrom(), 1e-4 * 332.0);
  EXPECT_NEAR(kT_kcal_per_mol(298.15), kT_kcal(), 1e-6);
  EXPECT_NEAR(kT_kcal_per_mol(298.15), 0.592487, 1e-5);
}

TEST(CoulombPotential, SingleChargeIsAnalyticAtSeveralDistances) {
  const Vec3 c(1.0f, -2.0f, 0.5f);
  const std::vector<Atom> atoms{charge_at(c, 1.0f)};
  for (double r : {1.5, 2.0, 3.5, 5.0, 10.0, 25.0}) {
    const Vec3 dir = normalized(Vec3(0.3f, -0.8f, 0.52f));
    const float phi = coulomb_potential(atoms, c + dir * float(r));
    // φ = k q / (ε r) with ε = 4r, in kcal/(mol·e), divided by kT.
    const double expected = coulomb_kcal_angstrom() * 1.0 / (4.0 * r * r) / kT_kcal();
    EXPECT_NEAR(phi, expected, 2e-4 * expected) << "r = " << r;
  }
  // At 3 Å: 332.06/(4·9)/0.5925 = 15.57 kT/e.
  EXPECT_NEAR(coulomb_potential(atoms, c + Vec3(3, 0, 0)), 15.568, 0.01);
  // Constant dielectric 1 (vacuum): φ = k q / r.
  CoulombOptions vacuum;
  vacuum.distance_dependent = false;
  vacuum.dielectric = 1.0f;
  EXPECT_NEAR(coulomb_potential(atoms, c + Vec3(0, 0, 7), vacuum), coulomb_kcal_angstrom() / 7.0 / kT_kcal(), 1e-2);
  // Temperature enters through kT only.
  CoulombOptions hot;
  hot.temperature = 2 * 298.15f;
  EXPECT_NEAR(coulomb_potential(atoms, c + Vec3(3, 0, 0), hot), 15.568 / 2, 0.01);
}

TEST(CoulombPotential, SignsAndSuperposition) {
  const Vec3 a(0, 0, 0), b(6, 0, 0);
  const std::vector<Atom> plus{charge_at(a, 1.0f)}, minus{charge_at(b, -0.5f)}, both{charge_at(a, 1.0f), charge_at(b, -0.5f)};
  const std::vector<Vec3> points{Vec3(2, 1, 0), Vec3(3, 0, 0), Vec3(5, 0.5f, -1), Vec3(-4, 3, 2), Vec3(10, 0, 0)};
  std::vector<float> pp, pm, pb;
  coulomb_potential(plus, points, pp);
  coulomb_potential(minus, points, pm);
  coulomb_potential(both, points, pb);
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_GT(pp[i], 0) << "positive charge gives positive potential";
    EXPECT_LT(pm[i], 0) << "negative charge gives negative potential";
    EXPECT_NEAR(pb[i], pp[i] + pm[i], 1e-5 * (std::fabs(pp[i]) + std::fabs(pm[i])));
  }
  // Midway: 1/(4·9) − 0.5/(4·9) of k/kT.
  EXPECT_NEAR(pb[1], coulomb_kcal_angstrom() * 0.5 / 36.0 / kT_kcal(), 1e-3);
  // Near the negative charge the negative one dominates.
  EXPECT_LT(pb[2], 0);
  // An uncharged structure gives zero everywhere; so does no structure.
  std::vector<float> none;
  coulomb_potential({charge_at(a, 0.0f)}, points, none);
  for (float v : none) EXPECT_EQ(v, 0.0f);
}

TEST(CoulombPotential, MinimumDistanceClampAvoidsTheSingularity) {
  const std::vector<Atom> atoms{charge_at(Vec3(0, 0, 0), 1.0f)};
  const float at_centre = coulomb_potential(atoms, Vec3(0, 0, 0));
  const float at_clamp = coulomb_potential(atoms, Vec3(1.0f, 0, 0));
  EXPECT_TRUE(std::isfinite(at_centre));
  EXPECT_FLOAT_EQ(at_centre, at_clamp);
  EXPECT_FLOAT_EQ(coulomb_potential(atoms, Vec3(0.3f, 0.2f, 0)), at_clamp);
  CoulombOptions wide;
  wide.min_distance = 2.0f;
  EXPECT_NEAR(coulomb_potential(atoms, Vec3(0, 0, 0), wide), at_clamp / 4, 1e-4);
  EXPECT_NEAR(coulomb_potential(atoms, Vec3(3, 0, 0), wide), coulomb_potential(atoms, Vec3(3, 0, 0)), 1e-5);
}

TEST(CoulombPotential, BadOptionsNameTheOption) {
  const std::vector<Atom> atoms{charge_at(Vec3(0, 0, 0), 1.0f)};
  CoulombOptions o;
  o.dielectric = 0;
  EXPECT_THROW(coulomb_potential(atoms, Vec3(1, 0, 0), o), InputError);
  o = {};
  o.min_distance = -1;
  try {
    coulomb_potential(atoms, Vec3(1, 0, 0), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("min_distance"), std::string::npos);
  }
  o = {};
  o.temperature = 0;
  EXPECT_THROW(coulomb_potential(atoms, Vec3(1, 0, 0), o), InputError);
}

TEST(CoulombPotential, LysozymeFarFieldApproachesNetCharge) {
  // 2LZT with Asp66 protonated: net charge +9. Far away, ε = 4r gives φ ≈ k Q/(4 R²)/kT.
  const std::vector<Atom> atoms = pqr_atoms(test::data("pqr_electrostatics/2LZT-ASH66.pqr"));
  ASSERT_EQ(atoms.size(), 1961u);
  double q = 0;
  Vec3 centre;
  for (const Atom& a : atoms) {
    q += a.charge;
    centre += a.position / float(atoms.size());
  }
  EXPECT_NEAR(q, 9.0, 1e-3);
  for (double R : {1000.0, 2000.0}) {
    const float phi = coulomb_potential(atoms, centre + Vec3(float(R), 0, 0));
    const double expected = coulomb_kcal_angstrom() * q / (4 * R * R) / kT_kcal();
    EXPECT_NEAR(phi, expected, 0.05 * expected) << "R = " << R;
  }
}
