// The pluggable per-member attribute (SPEC §9): a scalar field sampled at surface points.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "nodes/coulomb_potential.hpp"  // for CoulombOptions
#include "nodes/opendx.hpp"             // for GridMap
#include "nodes/structure.hpp"          // for Structure
#include "nodes/vec3.hpp"               // for Vec3

namespace surfdiff {

// A scalar field of one member, evaluated at points in that member's own frame (a source
// member's points must be mapped back through the inverse alignment first).
class ScalarAttribute {
public:
  virtual ~ScalarAttribute() = default;
  virtual std::string name() const = 0;  // e.g. "potential (dx: file)"
  virtual std::string unit() const = 0;  // "kT/e"
  // out[i] = value at points[i] (out is resized); NaN where the attribute is undefined (outside a map).
  virtual void sample(const std::vector<Vec3>& points, std::vector<float>& out) const = 0;
};

// A map (an APBS .dx file or a map from apbs_potential()), trilinear, NaN outside, no wrap-around.
std::shared_ptr<const ScalarAttribute> grid_attribute(GridMap map, std::string name, std::string unit = "kT/e");

// The built-in screened Coulomb potential (kT/e) of a structure's charges (a PQR member).
// Throws InputError(structure path) when it has no charges.
std::shared_ptr<const ScalarAttribute> coulomb_attribute(const Structure& pqr_structure, CoulombOptions options = {});

// Samples every point; throws InputError(where, "N of M points lie outside the map, e.g. (x, y, z)")
// when any value is NaN.
std::vector<float> sample_all(const ScalarAttribute& attribute, const std::vector<Vec3>& points, const std::string& where);

}  // namespace surfdiff
