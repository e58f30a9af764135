// GROMACS XTC trajectories (xdrfile compressed coordinates): one ensemble member per frame, Å.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "nodes/vec3.hpp"  // for Vec3

namespace surfdiff {

// What a frame's header says, and where the frame lies in the file.
struct XtcFrameInfo {
  std::uint64_t offset = 0;     // byte offset of the frame (its magic number)
  std::uint64_t bytes = 0;      // bytes of the whole frame on disk
  std::int32_t step = 0;        // MD step
  float time = 0;               // ps
  std::array<float, 9> box{};   // nm, row-major 3×3 box vectors
};

// An XTC file opened for reading selected frames. Every frame is XDR (big-endian 4-byte
// items): magic 1995, natoms, step, time, the 3×3 box, natoms again; then either natoms·3 raw
// floats (natoms ≤ 9) or the compressed block: precision, minint[3], maxint[3], smallidx,
// a byte count and that many bytes (padded to a multiple of 4) of packed integer coordinates
// (positions·precision, in nm). The constructor walks the frame headers once, skipping each
// frame's packed bytes by their count, so opening reads only a few bytes per frame.
class XtcFile {
public:
  // Throws InputError(path, ...) for a missing or unreadable file, a first frame without the
  // magic number (not an XTC file), a damaged frame header (bad magic inside the file, an atom
  // count that changes, a negative byte count). A file that ends inside a frame is not an
  // error here: frames() counts the complete ones and truncated() tells.
  explicit XtcFile(const std::string& path);

  const std::string& path() const { return path_; }
  std::size_t atoms() const { return atoms_; }
  std::size_t frames() const { return info_.size(); }  // complete frames
  // True when the file ends inside frame frames() (0-based); truncation() then says where.
  bool truncated() const { return truncated_; }
  const std::string& truncation() const { return truncation_; }
  const XtcFrameInfo& info(std::size_t frame) const { return info_.at(frame); }

  // Decodes a complete frame (0-based) into Å (nm × 10). Throws InputError(path, ...) naming
  // the frame when it is past the complete frames or its packed data are inconsistent
  // (precision ≤ 0, minint > maxint, smallidx outside the table, bits running out, decoded
  // integers outside their range, more atoms than natoms).
  std::vector<Vec3> read_frame(std::size_t frame);

private:
  std::string path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  std::size_t atoms_ = 0;
  bool truncated_ = false;
  std::string truncation_;
  std::vector<XtcFrameInfo> info_;
  std::vector<unsigned char> buffer_;
};

}  // namespace surfdiff
