// libFuzzer target: read_structures() on arbitrary bytes as a PDB file (.pdb).
#include "fuzz/structure_check.hpp"  // for check_structure_file

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  surfdiff::fuzz::check_structure_file(data, size, ".pdb");
  return 0;
}
