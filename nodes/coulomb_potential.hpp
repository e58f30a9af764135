// A built-in screened Coulomb potential from PQR charges (Chimera's "Coulombic": ε = 4r), in kT/e.
#pragma once

#include <vector>

#include "nodes/structure.hpp"  // for Atom
#include "nodes/vec3.hpp"       // for Vec3

namespace surfdiff {

// Coulomb's constant in the units of molecular mechanics: e²/(4π ε₀ · 1 Å) = 332.0636 kcal/mol
// (the value AMBER and Chimera use).
constexpr double kCoulombKcalAngstrom = 332.0636;  // kcal·Å/(mol·e²)
// The molar gas constant R = k_B·N_A = 8.314462618 J/(mol·K) / 4184 J/kcal.
constexpr double kGasConstantKcal = 1.987204259e-3;  // kcal/(mol·K)

struct CoulombOptions {
  // Dielectric: ε(r) = dielectric · r/Å when distance_dependent (Chimera: 4r), else a constant.
  float dielectric = 4.0f;
  bool distance_dependent = true;
  // Distances below this count as this (Å): a point at an atom centre gets a finite value,
  // q·k/(4·min_distance²) with the defaults. Surface points lie ≥ ~1.5 Å from atom centres,
  // so the clamp only matters inside atoms.
  float min_distance = 1.0f;
  float temperature = 298.15f;  // K: kT = R·T converts kcal/(mol·e) to kT/e (0.5925 kcal/mol at 298.15 K)
};

// kT in kcal/mol at temperature T (K).
constexpr double kT_kcal_per_mol(double temperature) { return kGasConstantKcal * temperature; }

// φ(x) = Σ_i k·q_i / (ε(r_i)·r_i) / kT with r_i = max(|x − x_i|, min_distance), in kT/e
// (positive charges give positive potential). out is resized to points.size(). Evaluated
// directly at the points (no grid), serially, in double precision: O(points · atoms).
// Throws InputError naming the option for a non-positive dielectric, min_distance or temperature.
void coulomb_potential(const std::vector<Atom>& atoms, const std::vector<Vec3>& points,
                       std::vector<float>& out, const CoulombOptions& options = {});

// The same at one point.
float coulomb_potential(const std::vector<Atom>& atoms, const Vec3& point, const CoulombOptions& options = {});

}  // namespace surfdiff
