// Backbone tubes for context (SPEC §11): a smooth tube through each chain's CA trace.
#pragma once

// Backbone tubes for context in the comparative view (SPEC §11): a smooth tube through each
// chain's CA trace (Catmull-Rom spline, parallel-transported frames), as a triangle mesh.

#include <vector>

#include "nodes/mesh.hpp"       // for Mesh
#include "nodes/structure.hpp"  // for Structure
#include "nodes/vec3.hpp"       // for Vec3

namespace surfdiff::render {

struct TubeOptions {
  float radius = 0.4f;           // Å
  int sides = 10;                // vertices around the tube
  int samples_per_residue = 4;   // spline samples between consecutive CA atoms
  float max_ca_gap = 4.3f;       // Å: consecutive CA atoms farther apart start a new piece (chain break)
};

// The CA traces of s: one polyline per chain piece, in file order (alpha carbons of amino
// acids only: atom name CA, element C).
std::vector<std::vector<Vec3>> ca_traces(const Structure& s, const TubeOptions& options = {});

// A closed tube (with end caps) around every CA trace of s with at least two atoms; outward
// normals, counter-clockwise triangles. Empty for a structure without CA atoms.
Mesh backbone_tubes(const Structure& s, const TubeOptions& options = {});

}  // namespace surfdiff::render
