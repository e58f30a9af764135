// DCD reader: every frame of the adk DIMS trajectory against MDAnalysis, truncation, bad files,
// a unit-cell file written by MDAnalysis, byte order and 8-byte record markers.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "nodes/dcd.hpp"
#include "nodes/error.hpp"
#include "nodes/trajectory.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

std::string reference_script(const std::string& name) {
  return std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/" + name;
}

// Frames as MDAnalysis reads them (tests/reference/mdanalysis_frames.py).
struct Reference {
  long total = 0;
  std::size_t atoms = 0;
  std::vector<long> frames;
  std::vector<std::vector<Vec3>> xyz;
};

Reference mdanalysis(const std::string& topology, const std::string& trajectory, const std::string& scratch) {
  const std::string out = scratch + "/mdanalysis.bin";
  const test::CommandResult r =
      test::run({test::python3(), "-W", "ignore", reference_script("mdanalysis_frames.py"), topology, trajectory, out});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  Reference ref;
  std::ifstream in(out, std::ios::binary);
  std::int32_t head[3] = {0, 0, 0};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  ref.total = head[0];
  ref.atoms = std::size_t(head[1]);
  for (int k = 0; k < head[2] && in; ++k) {
    std::int32_t frame = 0;
    in.read(reinterpret_cast<char*>(&frame), 4);
    std::vector<float> v(ref.atoms * 3);
    in.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * 4));
    std::vector<Vec3> xyz(ref.atoms);
    for (std::size_t i = 0; i < ref.atoms; ++i) xyz[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    ref.frames.push_back(frame);
    ref.xyz.push_back(std::move(xyz));
  }
  EXPECT_TRUE(in) << "short reference file " << out;
  return ref;
}

float max_abs_diff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  EXPECT_EQ(a.size(), b.size());
  float m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    for (int c = 0; c < 3; ++c) m = std::max(m, std::fabs(a[i][c] - b[i][c]));
  return m;
}

std::string dims() { return test::data("adk/adk_dims.dcd"); }
std::string adk_open() { return test::data("adk/adk_open.pdb"); }

// The first `bytes` bytes of `source` written to `path` (a cut copy).
void copy_prefix(const std::string& source, const std::string& path, std::size_t bytes) {
  std::string content = test::read_file(source);
  ASSERT_LE(bytes, content.size());
  content.resize(bytes);
  test::write_file(path, content);
}

template <class F>
void expect_input_error(F&& f, const std::string& where, const std::vector<std::string>& texts) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    for (const std::string& t : texts) EXPECT_NE(e.problem().find(t), std::string::npos) << "'" << t << "' not in: " << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "multi-line message: " << e.what();
  }
}

// A DCD written here from given frames, in a chosen byte order and marker width, with or
// without a unit cell record (CHARMM layout, ICNTRL[19] = 24).
void write_dcd(const std::string& path, const std::vector<std::vector<Vec3>>& frames, bool big_endian, int marker,
               bool unit_cell) {
  std::string out;
  const auto put = [&](std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      const int shift = big_endian ? 8 * (bytes - 1 - i) : 8 * i;
      out.push_back(char((v >> shift) & 0xff));
    }
  };
  const auto put_float = [&](float f) {
    std::uint32_t bits;
    std::memcpy(&bits, &f, 4);
    put(bits, 4);
  };
  const std::size_t n = frames.at(0).size();
  put(84, marker);
  out += "CORD";
  std::int32_t icntrl[20] = {0};
  icntrl[0] = std::int32_t(frames.size());
  icntrl[10] = unit_cell ? 1 : 0;
  icntrl[19] = 24;
  for (std::int32_t v : icntrl) put(std::uint32_t(v), 4);
  put(84, marker);
  put(4 + 80, marker);
  put(1, 4);
  out += std::string(80, ' ').replace(0, 19, "* written by a test");
  put(4 + 80, marker);
  put(4, marker), put(std::uint32_t(n), 4), put(4, marker);
  for (const std::vector<Vec3>& f : frames) {
    if (unit_cell) {
      put(48, marker);
      for (int i = 0; i < 6; ++i) {
        const double d = 40.0 + i;
        std::uint64_t bits;
        std::memcpy(&bits, &d, 8);
        put(bits, 8);
      }
      put(48, marker);
    }
    for (int c = 0; c < 3; ++c) {
      put(4 * n, marker);
      for (const Vec3& p : f) put_float(p[c]);
      put(4 * n, marker);
    }
  }
  test::write_file(path, out);
}

}  // namespace

TEST(Dcd, EveryFrameMatchesMdanalysis) {
  const std::string scratch = test::scratch_dir("dcd_mdanalysis");
  const Reference ref = mdanalysis(adk_open(), dims(), scratch);
  ASSERT_EQ(ref.total, 98);
  ASSERT_EQ(ref.atoms, 3341u);

  const auto t0 = std::chrono::steady_clock::now();
  DcdFile dcd(dims());
  std::vector<std::vector<Vec3>> ours;
  for (std::size_t f = 0; f < dcd.frames(); ++f) ours.push_back(dcd.read_frame(f));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  EXPECT_EQ(dcd.atoms(), 3341u);
  EXPECT_EQ(dcd.frames(), 98u);  // counted from the file size
  EXPECT_EQ(dcd.header_nset(), 500);  // the stale header value
  EXPECT_FALSE(dcd.truncated());
  EXPECT_FALSE(dcd.has_unit_cell());
  EXPECT_FALSE(dcd.big_endian());
  EXPECT_EQ(dcd.marker_bytes(), 4);
  ASSERT_EQ(ours.size(), ref.xyz.size());
  float worst = 0;
  for (std::size_t f = 0; f < ours.size(); ++f) {
    EXPECT_EQ(ref.frames[f], long(f));
    const float d = max_abs_diff(ours[f], ref.xyz[f]);
    EXPECT_LE(d, 1e-4f) << "frame " << f;
    worst = std::max(worst, d);
  }
  // Consecutive frames differ (a transition path), so the comparison is not trivially equal.
  EXPECT_GT(max_abs_diff(ours.front(), ours.back()), 1.0f);
  std::cout << "[ measure  ] adk_dims.dcd: 98 frames x 3341 atoms read in " << ms
            << " ms; max |ours - MDAnalysis| = " << worst << " A\n";
}

TEST(Dcd, TruncatedFileNamesTheFrameAndKeepsTheFramesBefore) {
  const std::string scratch = test::scratch_dir("dcd_truncated");
  DcdFile whole(dims());
  const std::string cut = scratch + "/cut.dcd";
  copy_prefix(dims(), cut, std::size_t(whole.first_frame_offset() + 57 * whole.frame_bytes() + whole.frame_bytes() / 2));

  DcdFile part(cut);
  EXPECT_EQ(part.frames(), 57u);
  EXPECT_TRUE(part.truncated());
  EXPECT_NE(part.truncation().find("frame 57"), std::string::npos) << part.truncation();
  expect_input_error([&] { part.read_frame(57); }, cut, {"frame 57", "truncated"});

  // Every frame before the cut reads exactly as in the whole file.
  const TrajectoryFrames before = read_trajectory(cut, FrameSelection::parse(":57"));
  ASSERT_EQ(before.frame_numbers.size(), 57u);
  EXPECT_TRUE(before.truncated);
  for (long f : {0L, 30L, 56L}) EXPECT_EQ(max_abs_diff(before.coordinates[std::size_t(f)], whole.read_frame(std::size_t(f))), 0.0f);

  // Selections that reach the cut are refused, naming the frame.
  expect_input_error([&] { read_trajectory(cut, FrameSelection{}); }, cut, {"frame 57", "truncated"});
  expect_input_error([&] { read_trajectory(cut, FrameSelection::parse("50:58")); }, cut, {"frame 57", "truncated"});
  expect_input_error([&] { read_trajectory(cut, FrameSelection::parse("::7")); }, cut, {"frame 57", "truncated"});

  // A cut inside the header.
  const std::string head = scratch + "/head.dcd";
  copy_prefix(dims(), head, 150);
  expect_input_error([&] { DcdFile d(head); }, head, {"header"});
}

TEST(Dcd, RefusesFilesThatAreNotDcd) {
  const std::string scratch = test::scratch_dir("dcd_bad");
  const std::string pdb = scratch + "/text.dcd";
  test::write_file(pdb, test::read_file(adk_open()));
  expect_input_error([&] { DcdFile d(pdb); }, pdb, {"not a DCD"});
  const std::string empty = scratch + "/empty.dcd";
  test::write_file(empty, "");
  expect_input_error([&] { DcdFile d(empty); }, empty, {"empty"});
  const std::string missing = scratch + "/missing.dcd";
  expect_input_error([&] { DcdFile d(missing); }, missing, {"no such file"});
  expect_input_error([&] { DcdFile d(scratch); }, scratch, {"directory"});
}

TEST(Dcd, RefusesFixedAtomsAndDamagedRecords) {
  const std::string scratch = test::scratch_dir("dcd_damaged");
  std::string bytes = test::read_file(dims());
  // NAMNF is ICNTRL[8]: bytes 4 (marker) + 4 ("CORD") + 8·4.
  std::string fixed = bytes;
  fixed[40] = 10;
  const std::string fixed_path = scratch + "/fixed.dcd";
  test::write_file(fixed_path, fixed);
  expect_input_error([&] { DcdFile d(fixed_path); }, fixed_path, {"fixed atoms"});

  // An absurd atom count: no complete frame fits in the file, nothing is allocated for it.
  std::string huge = bytes;
  const std::size_t natom_at = 4 + 84 + 4 + 4 + 244 + 4 + 4;
  ASSERT_EQ(static_cast<unsigned char>(huge[natom_at]) + 256 * static_cast<unsigned char>(huge[natom_at + 1]), 3341);
  huge[natom_at + 3] = 0x70;
  const std::string huge_path = scratch + "/huge.dcd";
  test::write_file(huge_path, huge);
  DcdFile h(huge_path);
  EXPECT_EQ(h.frames(), 0u);
  EXPECT_TRUE(h.truncated());
  expect_input_error([&] { read_trajectory(huge_path, FrameSelection{}); }, huge_path, {"frame 0", "truncated"});

  // Frame 3's X record marker overwritten: frame 3 is refused, frames 2 and 4 still read.
  DcdFile whole(dims());
  std::string broken = bytes;
  broken[std::size_t(whole.first_frame_offset() + 3 * whole.frame_bytes())] ^= 0x5a;
  const std::string broken_path = scratch + "/marker.dcd";
  test::write_file(broken_path, broken);
  DcdFile d(broken_path);
  expect_input_error([&] { d.read_frame(3); }, broken_path, {"frame 3", "marker"});
  EXPECT_EQ(max_abs_diff(d.read_frame(2), whole.read_frame(2)), 0.0f);
  EXPECT_EQ(max_abs_diff(d.read_frame(4), whole.read_frame(4)), 0.0f);
}

TEST(Dcd, UnitCellFileWrittenByMdanalysis) {
  const std::string scratch = test::scratch_dir("dcd_unit_cell");
  const std::string cell = scratch + "/cell.dcd";
  const test::CommandResult w = test::run(
      {test::python3(), "-W", "ignore", reference_script("mdanalysis_write_dcd.py"), adk_open(), dims(), cell, "6"});
  ASSERT_EQ(w.exit_code, 0) << w.out;
  DcdFile d(cell);
  EXPECT_TRUE(d.has_unit_cell());
  EXPECT_EQ(d.frames(), 6u);
  const Reference ref = mdanalysis(adk_open(), cell, scratch);
  ASSERT_EQ(ref.xyz.size(), 6u);
  DcdFile original(dims());
  for (std::size_t f = 0; f < 6; ++f) {
    const std::vector<Vec3> xyz = d.read_frame(f);
    EXPECT_LE(max_abs_diff(xyz, ref.xyz[f]), 1e-4f) << "frame " << f;
    EXPECT_LE(max_abs_diff(xyz, original.read_frame(f)), 1e-4f) << "frame " << f;
  }
}

TEST(Dcd, ByteOrderAndMarkerWidthAreDetected) {
  const std::string scratch = test::scratch_dir("dcd_layouts");
  DcdFile source(dims());
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t f : {0u, 40u, 97u}) frames.push_back(source.read_frame(f));
  for (bool big : {false, true})
    for (int marker : {4, 8})
      for (bool cell : {false, true}) {
        const std::string path = scratch + "/layout_" + std::to_string(big) + std::to_string(marker) + std::to_string(cell) + ".dcd";
        write_dcd(path, frames, big, marker, cell);
        DcdFile d(path);
        EXPECT_EQ(d.big_endian(), big) << path;
        EXPECT_EQ(d.marker_bytes(), marker) << path;
        EXPECT_EQ(d.has_unit_cell(), cell) << path;
        ASSERT_EQ(d.frames(), 3u) << path;
        for (std::size_t f = 0; f < 3; ++f) EXPECT_EQ(max_abs_diff(d.read_frame(f), frames[f]), 0.0f) << path;
      }
}
