#include "nodes/coulomb_potential.hpp"

#include <algorithm>
#include <cmath>

#include "nodes/error.hpp"  // for InputError

namespace surfdiff {

namespace {

void check(const CoulombOptions& o) {
  if (!(o.dielectric > 0)) throw InputError("coulomb dielectric", "must be positive");
  if (!(o.min_distance > 0)) throw InputError("coulomb min_distance", "must be positive (Å)");
  if (!(o.temperature > 0)) throw InputError("coulomb temperature", "must be positive (K)");
}

}  // namespace

void coulomb_potential(const std::vector<Atom>& atoms, const std::vector<Vec3>& points,
                       std::vector<float>& out, const CoulombOptions& options) {
  check(options);
  // Structure of arrays of the charged atoms only (uncharged atoms add nothing).
  std::vector<double> x, y, z, q;
  for (const Atom& a : atoms) {
    if (a.charge == 0.0f) continue;
    x.push_back(a.position.x);
    y.push_back(a.position.y);
    z.push_back(a.position.z);
    q.push_back(a.charge);
  }
  const double rmin = options.min_distance;
  // k/kT, and the constant part of ε: ε = dielectric·r or ε = dielectric.
  const double scale = kCoulombKcalAngstrom / kT_kcal_per_mol(options.temperature) / options.dielectric;
  out.resize(points.size());
  const std::size_t n = q.size();
  for (std::size_t p = 0; p < points.size(); ++p) {
    const double px = points[p].x, py = points[p].y, pz = points[p].z;
    double sum = 0;
    if (options.distance_dependent) {
      const double r2min = rmin * rmin;
      for (std::size_t i = 0; i < n; ++i) {
        const double dx = px - x[i], dy = py - y[i], dz = pz - z[i];
        sum += q[i] / std::max(dx * dx + dy * dy + dz * dz, r2min);  // q / (r · r)
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        const double dx = px - x[i], dy = py - y[i], dz = pz - z[i];
        sum += q[i] / std::max(std::sqrt(dx * dx + dy * dy + dz * dz), rmin);
      }
    }
    out[p] = float(scale * sum);
  }
}

float coulomb_potential(const std::vector<Atom>& atoms, const Vec3& point, const CoulombOptions& options) {
  std::vector<float> out;
  coulomb_potential(atoms, std::vector<Vec3>{point}, out, options);
  return out[0];
}

}  // namespace surfdiff
