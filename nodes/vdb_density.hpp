// Access to the OpenVDB FloatGrid behind a Density (includes OpenVDB: keep to few files).
#pragma once

#include <openvdb/openvdb.h>

#include "nodes/gaussian_density.hpp"

namespace surfdiff {

struct VdbDensity {
  openvdb::FloatGrid::Ptr grid;  // index space = the Density's lattice nodes
};

}  // namespace surfdiff
