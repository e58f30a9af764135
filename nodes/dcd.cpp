// DCD reader: Fortran records with detected byte order and marker width, frames by file size.
#include "nodes/dcd.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "nodes/error.hpp"

namespace fs = std::filesystem;

namespace surfdiff {
namespace {

std::uint64_t load_uint(const unsigned char* p, int bytes, bool big_endian) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) {
    const int shift = big_endian ? 8 * (bytes - 1 - i) : 8 * i;
    v |= std::uint64_t(p[i]) << shift;
  }
  return v;
}

std::int32_t load_int32(const unsigned char* p, bool big_endian) {
  return std::int32_t(std::uint32_t(load_uint(p, 4, big_endian)));
}

float load_float(const unsigned char* p, bool big_endian) {
  const std::uint32_t bits = std::uint32_t(load_uint(p, 4, big_endian));
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::string frame_name(std::size_t frame) { return "frame " + std::to_string(frame) + " (0-based)"; }

}  // namespace

DcdFile::DcdFile(const std::string& path) : path_(path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "no such file");
  if (fs::is_directory(st)) throw InputError(path, "is a directory, not a DCD trajectory");
  in_.open(path, std::ios::binary);
  if (!in_) throw InputError(path, std::string("cannot be read: ") + std::strerror(errno));
  file_size_ = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot be read: " + ec.message());
  if (file_size_ == 0) throw InputError(path, "empty file");

  // The header records are small: read up to 1 MiB and parse them from memory.
  std::vector<unsigned char> head(std::size_t(std::min<std::uint64_t>(file_size_, 1 << 20)));
  in_.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
  if (!in_) throw InputError(path, "cannot be read");

  // First marker: 84 in one of four encodings.
  const auto first_is_84 = [&](int bytes, bool big) {
    return head.size() >= std::size_t(bytes) + 4 && load_uint(head.data(), bytes, big) == 84 &&
           std::memcmp(head.data() + bytes, "CORD", 4) == 0;
  };
  if (first_is_84(4, false)) {
    marker_ = 4, big_endian_ = false;
  } else if (first_is_84(4, true)) {
    marker_ = 4, big_endian_ = true;
  } else if (first_is_84(8, false)) {
    marker_ = 8, big_endian_ = false;
  } else if (first_is_84(8, true)) {
    marker_ = 8, big_endian_ = true;
  } else {
    throw InputError(path, "not a DCD file (no 84-byte \"CORD\" header record)");
  }

  std::size_t pos = 0;
  // Reads one record's framing at pos: returns the payload offset and length, checks the end marker.
  const auto record = [&](const char* what, std::size_t& payload) -> std::uint64_t {
    if (pos + std::size_t(marker_) > head.size())
      throw InputError(path, std::string("truncated header: the ") + what + " record is missing");
    const std::uint64_t len = load_uint(head.data() + pos, marker_, big_endian_);
    payload = pos + std::size_t(marker_);
    if (len > head.size() || payload + len + std::size_t(marker_) > head.size())
      throw InputError(path, std::string("truncated or damaged header: the ") + what + " record claims " +
                                 std::to_string(len) + " bytes");
    const std::uint64_t end = load_uint(head.data() + payload + len, marker_, big_endian_);
    if (end != len)
      throw InputError(path, std::string("damaged header: the ") + what + " record's end marker is " +
                                 std::to_string(end) + ", not " + std::to_string(len));
    pos = std::size_t(payload + len + std::size_t(marker_));
    return len;
  };

  std::size_t p = 0;
  record("CORD", p);
  std::int32_t icntrl[20];
  for (int i = 0; i < 20; ++i) icntrl[i] = load_int32(head.data() + p + 4 + 4 * i, big_endian_);
  nset_ = icntrl[0];
  const bool charmm = icntrl[19] != 0;
  unit_cell_ = charmm && icntrl[10] != 0;
  four_dims_ = charmm && icntrl[11] != 0;
  const std::int32_t namnf = icntrl[8];

  const std::uint64_t title_len = record("title", p);
  if (title_len < 4) throw InputError(path, "damaged header: the title record has " + std::to_string(title_len) + " bytes");

  const std::uint64_t natom_len = record("atom count", p);
  if (natom_len != 4)
    throw InputError(path, "damaged header: the atom count record has " + std::to_string(natom_len) + " bytes, not 4");
  const std::int32_t natom = load_int32(head.data() + p, big_endian_);
  if (natom <= 0) throw InputError(path, "the header gives " + std::to_string(natom) + " atoms");
  atoms_ = std::size_t(natom);
  if (namnf < 0 || namnf > natom)
    throw InputError(path, "damaged header: NAMNF (fixed atoms) is " + std::to_string(namnf));
  if (namnf > 0)
    throw InputError(path, "has " + std::to_string(namnf) +
                               " fixed atoms (NAMNF > 0: frames after the first hold only free atoms); not supported");

  first_frame_ = pos;
  const std::uint64_t m = std::uint64_t(marker_);
  const std::uint64_t axis = 4 * std::uint64_t(atoms_) + 2 * m;
  frame_bytes_ = (unit_cell_ ? 48 + 2 * m : 0) + (four_dims_ ? 4 : 3) * axis;
  const std::uint64_t body = file_size_ - first_frame_;
  frames_ = std::size_t(body / frame_bytes_);
  const std::uint64_t rest = body % frame_bytes_;
  if (rest != 0) {
    truncated_ = true;
    truncation_ = frame_name(frames_) + " is truncated: the file ends " + std::to_string(rest) + " of its " +
                  std::to_string(frame_bytes_) + " bytes into it (" + std::to_string(frames_) +
                  " complete frames precede it)";
  }
  if (frames_ == 0 && !truncated_) throw InputError(path, "has no frames");
}

std::vector<Vec3> DcdFile::read_frame(std::size_t frame) {
  if (frame >= frames_) {
    if (truncated_ && frame == frames_) throw InputError(path_, truncation_);
    throw InputError(path_, frame_name(frame) + " is beyond the end: the file has " + std::to_string(frames_) +
                                " frames");
  }
  buffer_.resize(std::size_t(frame_bytes_));  // here, not on opening: a complete frame is in the file
  in_.clear();
  in_.seekg(std::streamoff(first_frame_ + frame * frame_bytes_));
  in_.read(reinterpret_cast<char*>(buffer_.data()), std::streamsize(buffer_.size()));
  if (!in_) throw InputError(path_, frame_name(frame) + " cannot be read");

  std::size_t pos = 0;
  // Checks one record of this frame and returns the offset of its payload.
  const auto record = [&](std::uint64_t expected, const char* what) {
    const std::uint64_t begin = load_uint(buffer_.data() + pos, marker_, big_endian_);
    const std::uint64_t end = load_uint(buffer_.data() + pos + std::size_t(marker_) + expected, marker_, big_endian_);
    if (begin != expected || end != expected)
      throw InputError(path_, frame_name(frame) + ": the " + what + " record has markers " + std::to_string(begin) +
                                  "/" + std::to_string(end) + ", expected " + std::to_string(expected) +
                                  " (damaged file or wrong header flags)");
    const std::size_t payload = pos + std::size_t(marker_);
    pos = payload + std::size_t(expected) + std::size_t(marker_);
    return payload;
  };
  if (unit_cell_) record(48, "unit cell");
  const std::uint64_t axis_bytes = 4 * std::uint64_t(atoms_);
  const std::size_t px = record(axis_bytes, "X");
  const std::size_t py = record(axis_bytes, "Y");
  const std::size_t pz = record(axis_bytes, "Z");
  if (four_dims_) record(axis_bytes, "W");

  std::vector<Vec3> out(atoms_);
  for (std::size_t i = 0; i < atoms_; ++i) {
    out[i] = Vec3(load_float(buffer_.data() + px + 4 * i, big_endian_), load_float(buffer_.data() + py + 4 * i, big_endian_),
                  load_float(buffer_.data() + pz + 4 * i, big_endian_));
    if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y) || !std::isfinite(out[i].z))
      throw InputError(path_, frame_name(frame) + ": atom " + std::to_string(i + 1) + " has a non-finite coordinate");
  }
  return out;
}

}  // namespace surfdiff
