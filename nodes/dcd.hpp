// CHARMM/NAMD/X-PLOR DCD trajectories: one ensemble member per frame, coordinates in Å.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "nodes/vec3.hpp"  // for Vec3

namespace surfdiff {

// A DCD file opened for random access to its frames. The layout is a sequence of Fortran
// unformatted records, each framed by a record marker (the record's byte count) before and
// after it:
//   header  "CORD" + 20 int32 ICNTRL (NSET, ISTART, NSAVC, ..., NAMNF = [8], ..., [10] unit
//           cell flag, [11] 4D flag, [19] CHARMM version; non-zero [19] means CHARMM layout)
//   title   int32 NTITLE + NTITLE × 80 characters
//   atoms   int32 NATOM
//   frames  [unit cell: 6 float64, CHARMM with ICNTRL[10] ≠ 0] X, Y, Z: NATOM float32 each
//           [W: NATOM float32, CHARMM with ICNTRL[11] ≠ 0]
// Byte order (little or big endian) and marker width (4 or 8 bytes) are detected from the
// first marker, which must be 84. The frame count comes from the file size (writers often leave
// NSET stale). Files with fixed atoms (NAMNF > 0: later frames hold only the free atoms) are
// refused.
class DcdFile {
public:
  // Opens and checks the header records. Throws InputError(path, ...) for a missing or
  // unreadable file, a file that is not a DCD (no 84-byte "CORD" record), a damaged header,
  // fixed atoms, or no atoms.
  explicit DcdFile(const std::string& path);

  const std::string& path() const { return path_; }
  std::size_t atoms() const { return atoms_; }
  // Number of complete frames.
  std::size_t frames() const { return frames_; }
  // True when the file ends inside frame frames() (0-based); truncation() then says where.
  bool truncated() const { return truncated_; }
  const std::string& truncation() const { return truncation_; }
  bool has_unit_cell() const { return unit_cell_; }
  bool big_endian() const { return big_endian_; }
  int marker_bytes() const { return marker_; }
  long header_nset() const { return nset_; }     // NSET as the header states it (may be stale)
  std::uint64_t frame_bytes() const { return frame_bytes_; }
  std::uint64_t first_frame_offset() const { return first_frame_; }

  // Coordinates of a complete frame (0-based), Å. Throws InputError(path, ...) naming the
  // frame for a frame index past the complete frames or a record marker that does not match.
  std::vector<Vec3> read_frame(std::size_t frame);

private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0, first_frame_ = 0, frame_bytes_ = 0;
  std::size_t atoms_ = 0, frames_ = 0;
  long nset_ = 0;
  bool big_endian_ = false, unit_cell_ = false, four_dims_ = false, truncated_ = false;
  int marker_ = 4;
  std::string truncation_;
  std::vector<unsigned char> buffer_;
};

}  // namespace surfdiff
