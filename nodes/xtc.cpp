// XTC reader: XDR frame headers, and the packed integer coordinates of xdr3dfcoord decoded.
#include "nodes/xtc.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "nodes/error.hpp"

namespace fs = std::filesystem;

namespace surfdiff {
namespace {

constexpr std::int32_t kMagic = 1995;

// The integer sizes used for the small (delta-coded) atoms: entry i is about 2^(i/3), so three
// integers below entry i fit in i bits. Entries below kFirstSmall are unused.
constexpr std::uint32_t kMagicInts[] = {
    0,       0,       0,       0,       0,       0,        0,        0,        0,        8,
    10,      12,      16,      20,      25,      32,       40,       50,       64,       80,
    101,     128,     161,     203,     256,     322,      406,      512,      645,      812,
    1024,    1290,    1625,    2048,    2580,    3250,     4096,     5060,     6501,     8192,
    10321,   13003,   16384,   20642,   26007,   32768,    41285,    52015,    65536,    82570,
    104031,  131072,  165140,  208063,  262144,  330280,   416127,   524287,   660561,   832255,
    1048576, 1321122, 1664510, 2097152, 2642245, 3329021,  4194304,  5284491,  6658042,  8388607,
    10568983, 13316085, 16777216};
constexpr int kFirstSmall = 9;
constexpr int kLastSmall = int(sizeof kMagicInts / sizeof kMagicInts[0]) - 1;
static_assert(kLastSmall == 72, "the table runs from 0 to 2^24 in 72 steps");
static_assert(kMagicInts[kFirstSmall] == 8 && kMagicInts[kLastSmall] == (1u << 24), "table ends");

// A three-integer group wider than this per axis is stored axis by axis instead of packed.
constexpr std::int64_t kPackedLimit = 0xffffff;

std::int32_t be_int(const unsigned char* p) {
  return std::int32_t((std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
                      std::uint32_t(p[3]));
}

float be_float(const unsigned char* p) {
  const std::uint32_t bits = std::uint32_t(be_int(p));
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::string frame_name(std::size_t frame) { return "frame " + std::to_string(frame) + " (0-based)"; }

// Why a packed block cannot be decoded; read_frame turns it into an InputError.
struct Damaged {
  std::string what;
};

// Bits of a byte string, most significant bit of each byte first.
class BitStream {
public:
  BitStream(const unsigned char* data, std::size_t bytes) : data_(data), bits_(std::uint64_t(bytes) * 8) {}

  std::uint32_t take(int n) {  // 0 ≤ n ≤ 32
    if (pos_ + std::uint64_t(n) > bits_) throw Damaged{"the packed coordinates end early"};
    std::uint32_t v = 0;
    while (n > 0) {
      const unsigned byte = data_[pos_ >> 3];
      const int offset = int(pos_ & 7);
      const int chunk = std::min(8 - offset, n);
      const unsigned piece = (byte >> (8 - offset - chunk)) & ((1u << chunk) - 1u);
      v = (v << chunk) | piece;
      pos_ += std::uint64_t(chunk);
      n -= chunk;
    }
    return v;
  }

private:
  const unsigned char* data_;
  std::uint64_t bits_, pos_ = 0;
};

// Number of bits that hold the value `size` itself (the width the format reserves for
// integers below it): the smallest b with 2^b > size.
int bit_width(std::uint64_t size) {
  int b = 0;
  while (b < 64 && (std::uint64_t(1) << b) <= size) ++b;
  return b;
}

// Bits reserved for a group of three integers below sizes[0..2]: the bit width of their product.
int group_bits(const std::uint32_t sizes[3]) {
  unsigned char product[16] = {1};
  int used = 1;
  for (int a = 0; a < 3; ++a) {
    std::uint64_t carry = 0;
    for (int j = 0; j < used; ++j) {
      const std::uint64_t v = std::uint64_t(product[j]) * sizes[a] + carry;
      product[j] = static_cast<unsigned char>(v & 0xff);
      carry = v >> 8;
    }
    while (carry != 0) {
      product[used++] = static_cast<unsigned char>(carry & 0xff);
      carry >>= 8;
    }
  }
  while (used > 1 && product[used - 1] == 0) --used;
  return 8 * (used - 1) + bit_width(product[used - 1]);
}

// Reads a group of three integers stored as one number N = (v0·s1 + v1)·s2 + v2 in `bits`
// bits; the number's bytes come least significant first, 8 bits each, the last one partial.
void take_group(BitStream& in, int bits, const std::uint32_t sizes[3], std::int64_t out[3]) {
  unsigned char number[16] = {0};
  int count = 0;
  for (int left = bits; left > 0; left -= 8) number[count++] = static_cast<unsigned char>(in.take(std::min(left, 8)));
  for (int a = 2; a >= 1; --a) {  // long division by s2, then by s1, from the top byte down
    std::uint64_t remainder = 0;
    for (int j = count - 1; j >= 0; --j) {
      const std::uint64_t v = (remainder << 8) | number[j];
      number[j] = static_cast<unsigned char>(v / sizes[a]);
      remainder = v % sizes[a];
    }
    out[a] = std::int64_t(remainder);
  }
  std::uint64_t quotient = 0;
  for (int j = count - 1; j >= 0; --j) {
    if (quotient >> 56) throw Damaged{"a packed integer group overflows"};
    quotient = (quotient << 8) | number[j];
  }
  if (quotient >= sizes[0]) throw Damaged{"a packed integer lies outside its range"};
  out[0] = std::int64_t(quotient);
}

// The packed block of one frame, decoded into natoms × 3 integers (coordinate · precision).
// Each group is one "large" atom coded relative to minint, optionally followed by a run of
// "small" atoms coded as deltas from the previous atom in kMagicInts[smallidx]^3; the first
// small atom and the large one swap places (so a water's O follows its first H in the stream).
// A flag bit says whether a new 5-bit run code follows; without it the previous run length
// holds. The run code carries the run length (a multiple of 3 integers) and whether smallidx
// goes down, stays or goes up for the next group.
std::vector<std::int32_t> unpack(const unsigned char* data, std::size_t bytes, std::size_t natoms,
                                 const std::int32_t minint[3], const std::int32_t maxint[3], int smallidx) {
  std::uint32_t sizes[3];
  bool axis_by_axis = false;
  int axis_bits[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    if (minint[a] > maxint[a]) throw Damaged{"minint exceeds maxint"};
    const std::int64_t range = std::int64_t(maxint[a]) - minint[a] + 1;
    if (range > (std::int64_t(1) << 31)) throw Damaged{"the coordinate range is too large"};
    sizes[a] = std::uint32_t(range);
    if (range > kPackedLimit) axis_by_axis = true;
  }
  int large_bits = 0;
  if (axis_by_axis)
    for (int a = 0; a < 3; ++a) axis_bits[a] = bit_width(sizes[a]);
  else
    large_bits = group_bits(sizes);

  std::vector<std::int32_t> out;
  out.reserve(natoms * 3);
  const auto emit = [&](const std::int64_t c[3]) {
    if (out.size() >= natoms * 3) throw Damaged{"the packed coordinates hold more atoms than natoms"};
    for (int a = 0; a < 3; ++a) {
      if (c[a] < INT32_MIN || c[a] > INT32_MAX) throw Damaged{"a decoded coordinate overflows"};
      out.push_back(std::int32_t(c[a]));
    }
  };

  BitStream in(data, bytes);
  int run = 0;  // integers (3 per atom) in the current run of small atoms
  while (out.size() < natoms * 3) {
    std::int64_t large[3];
    if (axis_by_axis) {
      for (int a = 0; a < 3; ++a) {
        large[a] = in.take(axis_bits[a]);
        if (large[a] >= std::int64_t(sizes[a])) throw Damaged{"a packed integer lies outside its range"};
      }
    } else {
      take_group(in, large_bits, sizes, large);
    }
    for (int a = 0; a < 3; ++a) large[a] += minint[a];

    int change = 0;
    if (in.take(1)) {
      const int code = int(in.take(5));
      change = code % 3 - 1;
      run = code - code % 3;
    }
    if (run == 0) {
      emit(large);
    } else {
      if (smallidx < kFirstSmall || smallidx > kLastSmall) throw Damaged{"smallidx lies outside the size table"};
      const std::uint32_t side = kMagicInts[smallidx];
      const std::uint32_t small_sizes[3] = {side, side, side};
      const std::int64_t half = side / 2;
      std::int64_t prev[3] = {large[0], large[1], large[2]};
      for (int k = 0; k < run; k += 3) {
        std::int64_t delta[3], atom[3];
        take_group(in, smallidx, small_sizes, delta);
        for (int a = 0; a < 3; ++a) atom[a] = prev[a] + delta[a] - half;
        emit(atom);
        if (k == 0) emit(large);
        std::copy(atom, atom + 3, prev);
      }
    }
    smallidx += change;
  }
  return out;
}

}  // namespace

XtcFile::XtcFile(const std::string& path) : path_(path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "no such file");
  if (fs::is_directory(st)) throw InputError(path, "is a directory, not an XTC trajectory");
  in_.open(path, std::ios::binary);
  if (!in_) throw InputError(path, std::string("cannot be read: ") + std::strerror(errno));
  file_size_ = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot be read: " + ec.message());
  if (file_size_ == 0) throw InputError(path, "empty file");

  // Header: magic, natoms, step, time, box[9], natoms; packed frames add precision, minint[3],
  // maxint[3], smallidx and the byte count (92 bytes in all).
  constexpr std::uint64_t kHead = 56, kPackedHead = 92;
  unsigned char h[kPackedHead];
  std::uint64_t pos = 0;
  while (pos < file_size_) {
    const std::size_t frame = info_.size();
    const std::uint64_t left = file_size_ - pos;
    const std::size_t got = std::size_t(std::min(left, kPackedHead));
    in_.seekg(std::streamoff(pos));
    in_.read(reinterpret_cast<char*>(h), std::streamsize(got));
    if (!in_) throw InputError(path, frame_name(frame) + " cannot be read");
    if (got >= 4 && be_int(h) != kMagic) {
      if (frame == 0) throw InputError(path, "not an XTC file (no magic number 1995 at the start)");
      throw InputError(path, frame_name(frame) + " at byte " + std::to_string(pos) +
                                 " has no magic number 1995 (damaged file)");
    }
    const auto cut_header = [&] {
      truncated_ = true;
      truncation_ = frame_name(frame) + " is truncated: the file ends " + std::to_string(left) +
                    " bytes into it, inside its header (" + std::to_string(frame) + " complete frames precede it)";
    };
    if (left < kHead) {
      cut_header();
      break;
    }
    const std::int32_t natoms = be_int(h + 4);
    if (natoms <= 0) throw InputError(path, frame_name(frame) + " has " + std::to_string(natoms) + " atoms");
    if (frame == 0) atoms_ = std::size_t(natoms);
    if (std::size_t(natoms) != atoms_)
      throw InputError(path, frame_name(frame) + " has " + std::to_string(natoms) + " atoms, frame 0 has " +
                                 std::to_string(atoms_));
    if (be_int(h + 52) != natoms)
      throw InputError(path, frame_name(frame) + ": the coordinate block's atom count " + std::to_string(be_int(h + 52)) +
                                 " differs from the header's " + std::to_string(natoms) + " (damaged file)");
    std::uint64_t total = 0;
    if (natoms <= 9) {
      total = kHead + 12 * std::uint64_t(natoms);
    } else {
      if (left < kPackedHead) {
        cut_header();
        break;
      }
      const std::int32_t count = be_int(h + 88);
      if (count < 0) throw InputError(path, frame_name(frame) + " has a negative byte count (damaged file)");
      total = kPackedHead + ((std::uint64_t(count) + 3) / 4) * 4;
    }
    if (total > left) {
      truncated_ = true;
      truncation_ = frame_name(frame) + " is truncated: the file ends " + std::to_string(left) + " of its " +
                    std::to_string(total) + " bytes into it (" + std::to_string(frame) + " complete frames precede it)";
      break;
    }
    XtcFrameInfo fi;
    fi.offset = pos;
    fi.bytes = total;
    fi.step = be_int(h + 8);
    fi.time = be_float(h + 12);
    for (int i = 0; i < 9; ++i) fi.box[std::size_t(i)] = be_float(h + 16 + 4 * i);
    info_.push_back(fi);
    pos += total;
  }
}

std::vector<Vec3> XtcFile::read_frame(std::size_t frame) {
  if (frame >= info_.size()) {
    if (truncated_ && frame == info_.size()) throw InputError(path_, truncation_);
    throw InputError(path_, frame_name(frame) + " is beyond the end: the file has " + std::to_string(info_.size()) +
                                " frames");
  }
  const XtcFrameInfo& fi = info_[frame];
  buffer_.resize(std::size_t(fi.bytes));
  in_.clear();
  in_.seekg(std::streamoff(fi.offset));
  in_.read(reinterpret_cast<char*>(buffer_.data()), std::streamsize(buffer_.size()));
  if (!in_) throw InputError(path_, frame_name(frame) + " cannot be read");
  const unsigned char* p = buffer_.data();

  std::vector<Vec3> out;
  if (atoms_ <= 9) {  // raw floats, nm
    out.resize(atoms_);
    for (std::size_t i = 0; i < atoms_; ++i)
      out[i] = Vec3(be_float(p + 56 + 12 * i) * 10.0f, be_float(p + 60 + 12 * i) * 10.0f, be_float(p + 64 + 12 * i) * 10.0f);
  } else {
    const float precision = be_float(p + 56);
    if (!(precision > 0) || !std::isfinite(precision))
      throw InputError(path_, frame_name(frame) + " has precision " + std::to_string(precision) + " (damaged file)");
    std::int32_t minint[3], maxint[3];
    for (int a = 0; a < 3; ++a) {
      minint[a] = be_int(p + 60 + 4 * a);
      maxint[a] = be_int(p + 72 + 4 * a);
    }
    const int smallidx = be_int(p + 84);
    const std::size_t count = std::size_t(be_int(p + 88));
    // Every atom takes at least one bit: a larger natoms is damage (and must not be allocated).
    if (atoms_ > 8 * count + 8)
      throw InputError(path_, frame_name(frame) + ": " + std::to_string(count) + " packed bytes cannot hold " +
                                  std::to_string(atoms_) + " atoms (damaged file)");
    std::vector<std::int32_t> ints;
    try {  // smallidx is checked where a run of small atoms uses it: files without runs may leave it 0
      ints = unpack(p + 92, count, atoms_, minint, maxint, smallidx);
    } catch (const Damaged& d) {
      throw InputError(path_, frame_name(frame) + ": " + d.what + " (damaged file)");
    }
    // As xdrfile does: integer × (1/precision) in float, then nm → Å.
    const float inverse = 1.0f / precision;
    out.resize(atoms_);
    for (std::size_t i = 0; i < atoms_; ++i)
      out[i] = Vec3(float(ints[3 * i]) * inverse * 10.0f, float(ints[3 * i + 1]) * inverse * 10.0f,
                    float(ints[3 * i + 2]) * inverse * 10.0f);
  }
  for (std::size_t i = 0; i < atoms_; ++i)
    if (!std::isfinite(out[i].x) || !std::isfinite(out[i].y) || !std::isfinite(out[i].z))
      throw InputError(path_, frame_name(frame) + ": atom " + std::to_string(i + 1) + " has a non-finite coordinate");
  return out;
}

}  // namespace surfdiff
