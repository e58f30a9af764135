// OpenDX scalar maps as APBS writes them (potential in kT/e): reading, writing, trilinear sampling.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "nodes/vec3.hpp"  // for Vec3

namespace surfdiff {

// A regular, axis-aligned map: node (i, j, k) sits at origin + (i·delta.x, j·delta.y, k·delta.z).
// The spacing may differ per axis (APBS output usually does).
struct GridMap {
  Vec3 origin;              // Å, position of node (0, 0, 0)
  Vec3 delta;               // Å, spacing along x, y, z (each > 0)
  int nx = 0, ny = 0, nz = 0;
  std::vector<float> values;  // nx·ny·nz values, x fastest: index i + nx·(j + ny·k)

  std::size_t index(int i, int j, int k) const {
    return std::size_t(i) + std::size_t(nx) * (std::size_t(j) + std::size_t(ny) * std::size_t(k));
  }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
  // Position of the last node, origin + (n − 1)·delta per axis.
  Vec3 upper() const;
  // Trilinear interpolation. NaN when p lies outside the box [origin, upper()] (a tolerance of
  // 1e-4 lattice units absorbs float rounding of positions on a face). Never wraps around.
  float sample(const Vec3& p) const;
  // True when sample(p) is defined (same tolerance).
  bool contains(const Vec3& p) const;
};

struct OpenDxWriteOptions {
  std::string comment = "surfdiff map";  // written as a leading '#' line
  int digits = 9;                        // significant digits per value (9 round-trips a float)
};

// Reads an OpenDX map: `object 1 class gridpositions counts nx ny nz`, `origin x y z`, three
// `delta` lines (must be diagonal: one positive entry each, in x, y, z order), `object 2 class
// gridconnections ...` (optional), `object 3 class array type double|float rank 0 items N data
// follows`, then N values with z fastest, then y, then x; trailing `attribute`/`object`/
// `component` lines are ignored; '#' starts a comment. Throws InputError(path, problem) for a
// missing, empty or truncated file, missing or wrong counts (fewer than 2 nodes on an axis,
// items ≠ nx·ny·nz), non-orthogonal or non-positive deltas, and non-numeric or non-finite values.
GridMap read_opendx(const std::string& path);

// Parses OpenDX text; `where` names the source in errors.
GridMap parse_opendx(const std::string& text, const std::string& where);

// Writes map in the layout read_opendx() reads (APBS's, three values a line), atomically
// (a temporary file beside path, then rename). Throws InputError(path, ...) when it cannot write.
void write_opendx(const std::string& path, const GridMap& map, const OpenDxWriteOptions& options = {});

}  // namespace surfdiff
