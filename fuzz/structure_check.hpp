// Shared by the PDB, mmCIF and PQR fuzz targets: read the input with two selections and check what comes back.
#pragma once

#include <cmath>
#include <cstdlib>

#include "fuzz/fuzz_support.hpp"  // for input_file, expect_clean
#include "nodes/structure.hpp"    // for read_structures

namespace surfdiff::fuzz {

// Reads the bytes as a structure file with `extension`, once with the default selection and
// once keeping everything. What a reader returns must be usable downstream: at least one
// atom per member, finite coordinates, finite non-negative radii.
inline void check_structure_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const std::string path = input_file(data, size, extension);
  for (const bool keep_all : {false, true}) {
    expect_clean([&] {
      StructureOptions o;
      o.keep_waters = keep_all;
      o.keep_hetero = true;
      if (!keep_all) o.chains = "A";
      for (const Structure& s : read_structures(path, o)) {
        if (s.atoms.empty()) std::abort();
        for (const Atom& a : s.atoms)
          if (!std::isfinite(a.position.x) || !std::isfinite(a.position.y) || !std::isfinite(a.position.z) ||
              !std::isfinite(a.radius) || a.radius < 0)
            std::abort();
      }
    });
  }
}

}  // namespace surfdiff::fuzz
