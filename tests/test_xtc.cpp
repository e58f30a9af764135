// XTC reader: every frame of the 1m40 trajectory against MDAnalysis, truncation, damaged frames,
// and the raw-float layout of files with at most 9 atoms.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "nodes/error.hpp"
#include "nodes/trajectory.hpp"
#include "nodes/xtc.hpp"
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
    EXPECT_EQ(frame, k);
    std::vector<float> v(ref.atoms * 3);
    in.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * 4));
    std::vector<Vec3> xyz(ref.atoms);
    for (std::size_t i = 0; i < ref.atoms; ++i) xyz[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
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

std::string xtc() { return test::data("md_trajectories/1m40_100frames.xtc"); }
std::string topology() { return test::data("md_trajectories/1m40_sim.pdb"); }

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

void put_be(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(char((v >> s) & 0xff));
}
void put_be_float(std::string& out, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_be(out, bits);
}
void set_be(std::string& bytes, std::uint64_t offset, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) bytes[std::size_t(offset) + std::size_t(k)] = char((v >> (24 - 8 * k)) & 0xff);
}

}  // namespace

TEST(Xtc, EveryFrameMatchesMdanalysis) {
  const std::string scratch = test::scratch_dir("xtc_mdanalysis");
  const Reference ref = mdanalysis(topology(), xtc(), scratch);
  ASSERT_EQ(ref.total, 101);
  ASSERT_EQ(ref.atoms, 4061u);

  const auto t0 = std::chrono::steady_clock::now();
  XtcFile file(xtc());
  std::vector<std::vector<Vec3>> ours;
  for (std::size_t f = 0; f < file.frames(); ++f) ours.push_back(file.read_frame(f));
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  EXPECT_EQ(file.atoms(), 4061u);
  ASSERT_EQ(file.frames(), 101u);
  EXPECT_FALSE(file.truncated());
  for (std::size_t f = 1; f < file.frames(); ++f) {
    EXPECT_GT(file.info(f).step, file.info(f - 1).step);
    EXPECT_EQ(file.info(f).offset, file.info(f - 1).offset + file.info(f - 1).bytes);
  }
  ASSERT_EQ(ours.size(), ref.xyz.size());
  float worst = 0;
  for (std::size_t f = 0; f < ours.size(); ++f) {
    const float d = max_abs_diff(ours[f], ref.xyz[f]);
    EXPECT_LE(d, 0.01f) << "frame " << f;  // the file's precision, 1e-3 nm
    worst = std::max(worst, d);
  }
  EXPECT_GT(max_abs_diff(ours.front(), ours.back()), 0.5f);  // the frames do differ
  std::cout << "[ measure  ] 1m40_100frames.xtc: 101 frames x 4061 atoms read in " << ms
            << " ms; max |ours - MDAnalysis| = " << worst << " A\n";
}

TEST(Xtc, FilesWrittenByMdanalysisAtSeveralPrecisions) {
  // 1m40_100frames.xtc codes every atom on its own (it has no delta-coded runs: smallidx 0).
  // MDAnalysis's writer (xdrfile's compressor) packs the adk DIMS frames with runs of small
  // atoms; 7 digits make the range exceed 2^24 per axis (stored axis by axis), 1 digit is coarse.
  const std::string scratch = test::scratch_dir("xtc_written");
  const std::string adk = test::data("adk/adk_open.pdb"), dcd = test::data("adk/adk_dims.dcd");
  const TrajectoryFrames original = read_trajectory(dcd, FrameSelection::parse(":12"));
  for (int digits : {3, 7, 1}) {
    const std::string path = scratch + "/adk_" + std::to_string(digits) + ".xtc";
    const test::CommandResult w = test::run({test::python3(), "-W", "ignore", reference_script("mdanalysis_write_xtc.py"),
                                             adk, dcd, path, "12", std::to_string(digits)});
    ASSERT_EQ(w.exit_code, 0) << w.out;
    const Reference ref = mdanalysis(adk, path, scratch);
    XtcFile f(path);
    ASSERT_EQ(f.frames(), 12u);
    ASSERT_EQ(ref.xyz.size(), 12u);
    const float step_a = 10.0f * std::pow(10.0f, -float(digits));  // one integer step in Å
    float worst_ref = 0, worst_orig = 0;
    for (std::size_t k = 0; k < 12; ++k) {
      const std::vector<Vec3> xyz = f.read_frame(k);
      worst_ref = std::max(worst_ref, max_abs_diff(xyz, ref.xyz[k]));
      worst_orig = std::max(worst_orig, max_abs_diff(xyz, original.coordinates[k]));
    }
    EXPECT_LE(worst_ref, 1e-5f * 60) << digits << " digits";  // same integers, float rounding only
    EXPECT_LE(worst_orig, 0.5f * step_a + 1e-4f * 60) << digits << " digits";
    std::cout << "[ measure  ] adk frames as XTC, " << digits << " digits: max |ours - MDAnalysis| = " << worst_ref
              << " A, max |ours - DCD| = " << worst_orig << " A\n";
  }
  // smallidx is used by the runs here: outside the table it is refused.
  std::string bytes = test::read_file(scratch + "/adk_3.xtc");
  XtcFile f(scratch + "/adk_3.xtc");
  set_be(bytes, f.info(0).offset + 84, 99);
  const std::string bad = scratch + "/smallidx.xtc";
  test::write_file(bad, bytes);
  XtcFile b(bad);
  expect_input_error([&] { b.read_frame(0); }, bad, {"frame 0", "smallidx"});
  EXPECT_EQ(max_abs_diff(b.read_frame(1), f.read_frame(1)), 0.0f);
}

TEST(Xtc, TruncatedFileNamesTheFrameAndKeepsTheFramesBefore) {
  const std::string scratch = test::scratch_dir("xtc_truncated");
  XtcFile whole(xtc());
  const std::string bytes = test::read_file(xtc());
  struct Cut {
    const char* name;
    std::uint64_t at;
    const char* says;
  };
  const XtcFrameInfo& f50 = whole.info(50);
  for (const Cut& c : {Cut{"data", f50.offset + f50.bytes / 2, "of its"}, Cut{"header", f50.offset + 20, "header"},
                       Cut{"packed_header", f50.offset + 70, "header"}}) {
    const std::string cut = scratch + "/cut_" + c.name + ".xtc";
    test::write_file(cut, bytes.substr(0, std::size_t(c.at)));
    XtcFile part(cut);
    EXPECT_EQ(part.frames(), 50u) << c.name;
    EXPECT_TRUE(part.truncated());
    EXPECT_NE(part.truncation().find(c.says), std::string::npos) << part.truncation();
    expect_input_error([&] { part.read_frame(50); }, cut, {"frame 50", "truncated"});
    expect_input_error([&] { read_trajectory(cut, FrameSelection{}); }, cut, {"frame 50", "truncated"});
    expect_input_error([&] { read_trajectory(cut, FrameSelection::parse("40:60:5")); }, cut, {"frame 50"});
    const TrajectoryFrames before = read_trajectory(cut, FrameSelection::parse("40:50"));
    ASSERT_EQ(before.frame_numbers.size(), 10u);
    for (std::size_t k = 0; k < 10; ++k)
      EXPECT_EQ(max_abs_diff(before.coordinates[k], whole.read_frame(40 + k)), 0.0f) << c.name << " frame " << 40 + k;
  }
}

TEST(Xtc, RefusesFilesThatAreNotXtcAndDamagedFrames) {
  const std::string scratch = test::scratch_dir("xtc_bad");
  const std::string text = scratch + "/text.xtc";
  test::write_file(text, test::read_file(topology()));
  expect_input_error([&] { XtcFile f(text); }, text, {"not an XTC"});
  const std::string dcd = scratch + "/dcd.xtc";
  test::write_file(dcd, test::read_file(test::data("adk/adk_dims.dcd")));
  expect_input_error([&] { XtcFile f(dcd); }, dcd, {"not an XTC"});
  const std::string empty = scratch + "/empty.xtc";
  test::write_file(empty, "");
  expect_input_error([&] { XtcFile f(empty); }, empty, {"empty"});
  expect_input_error([&] { XtcFile f(scratch + "/missing.xtc"); }, scratch + "/missing.xtc", {"no such file"});

  XtcFile whole(xtc());
  const std::string bytes = test::read_file(xtc());
  // A wrong byte count in frame 3 misplaces frame 4: refused on opening, naming frame 4.
  std::string count = bytes;
  set_be(count, whole.info(3).offset + 88, 8);
  const std::string count_path = scratch + "/count.xtc";
  test::write_file(count_path, count);
  expect_input_error([&] { XtcFile f(count_path); }, count_path, {"frame 4", "magic"});
  // A changed atom count in frame 2.
  std::string natoms = bytes;
  set_be(natoms, whole.info(2).offset + 4, 4060);
  const std::string natoms_path = scratch + "/natoms.xtc";
  test::write_file(natoms_path, natoms);
  expect_input_error([&] { XtcFile f(natoms_path); }, natoms_path, {"frame 2", "4060"});
  // An absurd atom count (both fields of every frame) is refused without allocating for it.
  std::string huge = bytes;
  for (std::size_t f = 0; f < whole.frames(); ++f) {
    set_be(huge, whole.info(f).offset + 4, 2000000000u);
    set_be(huge, whole.info(f).offset + 52, 2000000000u);
  }
  const std::string huge_path = scratch + "/huge.xtc";
  test::write_file(huge_path, huge);
  XtcFile h(huge_path);
  EXPECT_EQ(h.frames(), 101u);
  expect_input_error([&] { h.read_frame(0); }, huge_path, {"frame 0", "2000000000 atoms"});
  // minint above maxint in frame 0: frame 0 refused, frame 1 unaffected.
  std::string range = bytes;
  set_be(range, whole.info(0).offset + 60, 4000);
  const std::string range_path = scratch + "/minint.xtc";
  test::write_file(range_path, range);
  XtcFile r(range_path);
  expect_input_error([&] { r.read_frame(0); }, range_path, {"frame 0", "minint"});
  EXPECT_EQ(max_abs_diff(r.read_frame(1), whole.read_frame(1)), 0.0f);
}

TEST(Xtc, CorruptPackedBytesNeverCrash) {
  // Random damage inside frame 0's packed bytes either decodes to finite positions or is
  // refused with an InputError naming frame 0; it never reads out of bounds (run under ASan).
  const std::string scratch = test::scratch_dir("xtc_corrupt");
  XtcFile whole(xtc());
  const std::string bytes = test::read_file(xtc());
  const XtcFrameInfo& f0 = whole.info(0);
  std::mt19937 rng(7);
  int refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string damaged = bytes;
    std::uniform_int_distribution<std::uint64_t> where(f0.offset + 92, f0.offset + f0.bytes - 1);
    for (int k = 0; k < 1 + trial % 4; ++k) damaged[std::size_t(where(rng))] = char(rng() & 0xff);
    const std::string path = scratch + "/damaged.xtc";
    test::write_file(path, damaged);
    XtcFile f(path);
    try {
      for (const Vec3& p : f.read_frame(0)) ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
    } catch (const InputError& e) {
      ++refused;
      EXPECT_NE(e.problem().find("frame 0"), std::string::npos) << e.what();
    }
  }
  std::cout << "[ measure  ] " << refused << " of 40 damaged frames refused, the rest decoded to finite positions\n";
}

TEST(Xtc, SmallSystemsStoreRawFloats) {
  // natoms ≤ 9: the frame holds natoms·3 plain floats (nm) after the header; MDAnalysis reads
  // the same file as the independent check.
  const std::string scratch = test::scratch_dir("xtc_small");
  const std::vector<Vec3> nm = {{0.1f, 0.2f, 0.3f}, {1.25f, -0.5f, 2.0f}, {-3.0f, 0.75f, 0.0625f}};
  std::string out;
  for (int frame = 0; frame < 2; ++frame) {
    put_be(out, 1995);
    put_be(out, 3);
    put_be(out, std::uint32_t(10 * frame));
    put_be_float(out, 0.5f * float(frame));
    for (int i = 0; i < 9; ++i) put_be_float(out, i % 4 == 0 ? 4.0f : 0.0f);
    put_be(out, 3);
    for (const Vec3& p : nm)
      for (int c = 0; c < 3; ++c) put_be_float(out, p[c] + 0.5f * float(frame));
  }
  const std::string path = scratch + "/three.xtc";
  test::write_file(path, out);
  const std::string pdb = scratch + "/three.pdb";
  test::write_file(pdb,
                   "ATOM      1  N   GLY A   1       1.000   2.000   3.000  1.00  0.00           N\n"
                   "ATOM      2  CA  GLY A   1      12.500  -5.000  20.000  1.00  0.00           C\n"
                   "ATOM      3  C   GLY A   1     -30.000   7.500   0.625  1.00  0.00           C\n"
                   "END\n");
  XtcFile f(path);
  ASSERT_EQ(f.frames(), 2u);
  EXPECT_EQ(f.atoms(), 3u);
  EXPECT_EQ(f.info(1).step, 10);
  EXPECT_FLOAT_EQ(f.info(1).time, 0.5f);
  const Reference ref = mdanalysis(pdb, path, scratch);
  ASSERT_EQ(ref.xyz.size(), 2u);
  for (std::size_t frame = 0; frame < 2; ++frame) {
    const std::vector<Vec3> xyz = f.read_frame(frame);
    EXPECT_LE(max_abs_diff(xyz, ref.xyz[frame]), 1e-5f);
    for (std::size_t i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(xyz[i][c], 10.0f * (nm[i][c] + 0.5f * float(frame)), 1e-5f);
  }
}
