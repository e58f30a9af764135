// Trajectories as ensemble members: frame selections, format dispatch, members from a topology
// (atom counts against Biopython, coordinates against MDAnalysis), clean errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "nodes/dcd.hpp"
#include "nodes/error.hpp"
#include "nodes/structure.hpp"
#include "nodes/trajectory.hpp"
#include "test_support.hpp"

using namespace surfdiff;

namespace {

std::string reference_script(const std::string& name) {
  return std::string(SURFDIFF_SOURCE_DIR) + "/tests/reference/" + name;
}

std::string dims() { return test::data("adk/adk_dims.dcd"); }
std::string adk_open() { return test::data("adk/adk_open.pdb"); }
std::string xtc() { return test::data("md_trajectories/1m40_100frames.xtc"); }
std::string xtc_topology() { return test::data("md_trajectories/1m40_sim.pdb"); }

template <class F>
void expect_input_error(F&& f, const std::string& where, const std::vector<std::string>& texts) {
  try {
    f();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), where) << e.what();
    for (const std::string& t : texts) EXPECT_NE(std::string(e.what()).find(t), std::string::npos) << "'" << t << "' not in: " << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "multi-line message: " << e.what();
  }
}

std::vector<long> frames_of(const std::string& text, std::size_t total) {
  return FrameSelection::parse(text).resolve(total, "traj.dcd");
}

std::vector<long> range(long start, long stop, long step) {
  std::vector<long> v;
  for (long f = start; f < stop; f += step) v.push_back(f);
  return v;
}

// Biopython's atom count of the first model (tests/reference/count_atoms.py).
std::size_t biopython_count(const std::string& path, const std::vector<std::string>& flags = {}) {
  std::vector<std::string> argv = {test::python3(), reference_script("count_atoms.py"), path};
  argv.insert(argv.end(), flags.begin(), flags.end());
  const test::CommandResult r = test::run(argv);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::istringstream in(r.out);
  std::size_t n = 0;
  in >> n;
  return n;
}

// One frame as MDAnalysis reads it (tests/reference/mdanalysis_frames.py).
std::vector<Vec3> mdanalysis_frame(const std::string& topology, const std::string& trajectory, long frame,
                                   const std::string& scratch) {
  const std::string out = scratch + "/frame.bin";
  const test::CommandResult r = test::run({test::python3(), "-W", "ignore", reference_script("mdanalysis_frames.py"),
                                           topology, trajectory, out, std::to_string(frame)});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(out, std::ios::binary);
  std::int32_t head[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  EXPECT_EQ(head[2], 1);
  EXPECT_EQ(head[3], frame);
  std::vector<float> v(std::size_t(head[1]) * 3);
  in.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * 4));
  EXPECT_TRUE(in);
  std::vector<Vec3> xyz(static_cast<std::size_t>(head[1]));
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = Vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  return xyz;
}

double elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST(FrameSelection, ParsesPythonLikeSlices) {
  EXPECT_EQ(frames_of("::7", 98), range(0, 98, 7));
  EXPECT_EQ(frames_of("::7", 98).size(), 14u);
  EXPECT_EQ(frames_of("10:", 98), range(10, 98, 1));
  EXPECT_EQ(frames_of(":50", 98), range(0, 50, 1));
  EXPECT_EQ(frames_of("90:95:2", 98), (std::vector<long>{90, 92, 94}));
  EXPECT_EQ(frames_of("", 98), range(0, 98, 1));
  EXPECT_EQ(frames_of(":", 98), range(0, 98, 1));
  EXPECT_EQ(frames_of("::", 98), range(0, 98, 1));
  EXPECT_EQ(frames_of(" 5 : 9 ", 98), range(5, 9, 1));
  EXPECT_EQ(frames_of("12", 98), (std::vector<long>{12}));
  EXPECT_EQ(frames_of("97", 98), (std::vector<long>{97}));
  EXPECT_EQ(frames_of(":98", 98), range(0, 98, 1));
  EXPECT_EQ(FrameSelection::parse("3:40:6").str(), "3:40:6");
  EXPECT_EQ(FrameSelection::parse("::7").str(), "::7");
  EXPECT_EQ(FrameSelection::parse("200:").str(), "200:");
  EXPECT_EQ(FrameSelection{}.str(), ":");
}

TEST(FrameSelection, RefusesBadTextAndSelectionsBeyondTheEnd) {
  for (const char* bad : {"a", "1:2:3:4", "1.5", "::0", "-3:", ":-1", "5:3", "4:4", "1e3", "::x", "0x10", "99999999999999999999"})
    expect_input_error([&] { FrameSelection::parse(bad); }, "--frames", {std::string("'") + bad + "'"});
  expect_input_error([&] { FrameSelection::parse("::0", "frames"); }, "frames", {"step"});
  expect_input_error([&] { frames_of("200:", 98); }, "traj.dcd", {"past the last frame", "98 frames"});
  expect_input_error([&] { frames_of("98", 98); }, "traj.dcd", {"past the last frame"});
  expect_input_error([&] { frames_of(":500", 98); }, "traj.dcd", {"past the end", "98 frames"});
}

TEST(Trajectory, ReadsSelectedFramesAndTimesBothFormats) {
  TrajectoryFrames all;
  double dcd_ms = 1e30;
  for (int repeat = 0; repeat < 3; ++repeat) {  // best of three: the machine is shared
    const auto t0 = std::chrono::steady_clock::now();
    all = read_trajectory(dims(), FrameSelection{});
    dcd_ms = std::min(dcd_ms, elapsed_ms(t0));
  }
  ASSERT_EQ(all.frame_numbers.size(), 98u);
  EXPECT_EQ(all.total_frames, 98u);
  EXPECT_EQ(all.atoms, 3341u);
  EXPECT_FALSE(all.truncated);

  const TrajectoryFrames every7 = read_trajectory(dims(), FrameSelection::parse("::7"), 3341);
  EXPECT_EQ(every7.frame_numbers, range(0, 98, 7));
  ASSERT_EQ(every7.coordinates.size(), 14u);
  for (std::size_t k = 0; k < 14; ++k) {
    ASSERT_EQ(every7.coordinates[k].size(), 3341u);
    EXPECT_TRUE(every7.coordinates[k] == all.coordinates[std::size_t(7 * k)]) << "frame " << 7 * k;
  }

  TrajectoryFrames x, x_last;
  double xtc_ms = 1e30, xtc_one_ms = 1e30;
  for (int repeat = 0; repeat < 3; ++repeat) {  // best of three: the machine is shared
    const auto t1 = std::chrono::steady_clock::now();
    x = read_trajectory(xtc(), FrameSelection{});
    xtc_ms = std::min(xtc_ms, elapsed_ms(t1));
    const auto t2 = std::chrono::steady_clock::now();
    x_last = read_trajectory(xtc(), FrameSelection::parse("100"));
    xtc_one_ms = std::min(xtc_one_ms, elapsed_ms(t2));
  }
  EXPECT_EQ(x.frame_numbers.size(), 101u);
  EXPECT_EQ(x.atoms, 4061u);
  ASSERT_EQ(x_last.coordinates.size(), 1u);
  EXPECT_TRUE(x_last.coordinates[0] == x.coordinates[100]);  // frames before it skipped by byte count
  std::cout << "[ measure  ] read_trajectory: adk_dims.dcd all 98 frames " << dcd_ms << " ms; 1m40_100frames.xtc all 101 frames "
            << xtc_ms << " ms, frame 100 alone " << xtc_one_ms << " ms\n";
}

TEST(Trajectory, FormatFromContentAndCleanErrors) {
  const std::string scratch = test::scratch_dir("trajectory_formats");
  const std::string dcd_bin = scratch + "/adk.bin", xtc_dat = scratch + "/md.dat";
  test::write_file(dcd_bin, test::read_file(dims()));
  test::write_file(xtc_dat, test::read_file(xtc()));
  EXPECT_TRUE(read_trajectory(dcd_bin, FrameSelection::parse("5")).coordinates[0] ==
              read_trajectory(dims(), FrameSelection::parse("5")).coordinates[0]);
  EXPECT_TRUE(read_trajectory(xtc_dat, FrameSelection::parse("5")).coordinates[0] ==
              read_trajectory(xtc(), FrameSelection::parse("5")).coordinates[0]);

  const std::string text = scratch + "/notes.trj";
  test::write_file(text, "not a trajectory\n");
  expect_input_error([&] { read_trajectory(text, FrameSelection{}); }, text, {"unknown trajectory format"});
  expect_input_error([&] { read_trajectory(scratch + "/none.dcd", FrameSelection{}); }, scratch + "/none.dcd", {"no such file"});
  expect_input_error([&] { read_trajectory(scratch + "/none.trj", FrameSelection{}); }, scratch + "/none.trj", {"no such file"});
  expect_input_error([&] { read_trajectory(dims(), FrameSelection{}, 2324); }, dims(), {"3341 atoms", "2324"});
  expect_input_error([&] { read_trajectory(dims(), FrameSelection::parse("98:")); }, dims(), {"past the last frame", "98 frames"});
  expect_input_error([&] { read_trajectory(xtc(), FrameSelection::parse(":102")); }, xtc(), {"past the end", "101 frames"});
}

TEST(TrajectoryMembers, AdkEverySeventhFrame) {
  const std::string scratch = test::scratch_dir("trajectory_members_adk");
  const std::vector<Structure> members = trajectory_members(adk_open(), dims(), FrameSelection::parse("::7"));
  ASSERT_EQ(members.size(), 14u);
  const std::size_t expected_atoms = biopython_count(adk_open());  // waters dropped, H kept
  EXPECT_EQ(expected_atoms, 3341u);
  const Structure topology = read_structures(adk_open()).front();
  for (std::size_t k = 0; k < members.size(); ++k) {
    EXPECT_EQ(members[k].label, "adk_dims#" + std::to_string(7 * k));
    EXPECT_EQ(members[k].path, dims());
    EXPECT_EQ(members[k].model, int(7 * k) + 1);
    EXPECT_EQ(members[k].atoms.size(), expected_atoms);
  }
  // Frame 7: coordinates are MDAnalysis's, atom identities the topology's.
  const std::vector<Vec3> ref = mdanalysis_frame(adk_open(), dims(), 7, scratch);
  const Structure& m7 = members[1];
  ASSERT_EQ(ref.size(), m7.atoms.size());
  float worst = 0, moved = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(m7.atoms[i].position[c] - ref[i][c]));
    moved = std::max(moved, norm(m7.atoms[i].position - topology.atoms[i].position));
    EXPECT_EQ(m7.atoms[i].name, topology.atoms[i].name);
    EXPECT_EQ(m7.atoms[i].residue, topology.atoms[i].residue);
    EXPECT_EQ(m7.atoms[i].seqid, topology.atoms[i].seqid);
    EXPECT_EQ(m7.atoms[i].radius, topology.atoms[i].radius);
  }
  EXPECT_LE(worst, 1e-4f);
  EXPECT_GT(moved, 0.5f);  // the frame is not the topology's own conformation
  EXPECT_TRUE(m7.atoms[100].position == read_trajectory(dims(), FrameSelection::parse("7")).coordinates[0][100]);
}

TEST(TrajectoryMembers, SelectionAppliedAfterTheCoordinates) {
  // 1m40 without hydrogens: Biopython's heavy-atom count, and each kept atom carries the
  // position of the same atom of the full frame.
  StructureOptions heavy;
  heavy.keep_hydrogens = false;
  const std::vector<Structure> members = trajectory_members(xtc_topology(), xtc(), FrameSelection::parse("95:"), heavy);
  ASSERT_EQ(members.size(), 6u);
  EXPECT_EQ(members[0].label, "1m40_100frames#95");
  EXPECT_EQ(members[5].label, "1m40_100frames#100");
  const std::size_t heavy_count = biopython_count(xtc_topology(), {"--drop-hydrogens"});
  EXPECT_EQ(members[0].atoms.size(), heavy_count);
  EXPECT_LT(heavy_count, 4061u);

  StructureOptions everything;
  everything.keep_waters = true;
  const Structure full_topology = read_structures(xtc_topology(), everything).front();
  const TrajectoryFrames frame98 = read_trajectory(xtc(), FrameSelection::parse("98"));
  std::size_t j = 0;
  for (std::size_t i = 0; i < full_topology.atoms.size(); ++i) {
    if (full_topology.atoms[i].hydrogen) continue;
    ASSERT_LT(j, members[3].atoms.size());
    EXPECT_EQ(members[3].atoms[j].name, full_topology.atoms[i].name);
    EXPECT_TRUE(members[3].atoms[j].position == frame98.coordinates[0][i]) << "atom " << i;
    ++j;
  }
  EXPECT_EQ(j, members[3].atoms.size());

  // A PQR topology carries its charges and radii into every member.
  const std::vector<Structure> pqr = trajectory_members(test::data("adk/adk_open.pqr"), dims(), FrameSelection::parse("3"));
  ASSERT_EQ(pqr.size(), 1u);
  EXPECT_TRUE(pqr[0].has_charges);
  const Structure pqr_topology = read_structures(test::data("adk/adk_open.pqr")).front();
  ASSERT_EQ(pqr[0].atoms.size(), pqr_topology.atoms.size());
  EXPECT_EQ(pqr[0].atoms[10].charge, pqr_topology.atoms[10].charge);
  EXPECT_EQ(pqr[0].atoms[10].radius, pqr_topology.atoms[10].radius);
}

TEST(TrajectoryMembers, MismatchesAndBadTopologiesAreRefused) {
  const std::string scratch = test::scratch_dir("trajectory_members_errors");
  const std::string calb = test::data("calb/1tca.pdb");
  expect_input_error([&] { trajectory_members(calb, dims(), FrameSelection{}); }, dims(), {calb, dims(), "3341", "2324"});
  expect_input_error([&] { trajectory_members(adk_open(), xtc(), FrameSelection{}); }, xtc(), {adk_open(), "4061", "3341"});
  expect_input_error([&] { trajectory_members(adk_open(), dims(), FrameSelection::parse("100:")); }, dims(), {"98 frames"});
  StructureOptions chain;
  chain.chains = "Q";
  expect_input_error([&] { trajectory_members(adk_open(), dims(), FrameSelection{}, chain); }, adk_open(), {"chain 'Q'"});

  // An alternate location in the topology: one record per atom is needed.
  std::string pdb = test::read_file(adk_open());
  const std::size_t atom = pdb.find("\nATOM", pdb.find("\nATOM") + 1) + 1;
  pdb[atom + 16] = 'A';
  const std::string altloc = scratch + "/altloc.pdb";
  test::write_file(altloc, pdb);
  expect_input_error([&] { trajectory_members(altloc, dims(), FrameSelection{}); }, altloc, {"alternate location 'A'"});

  // A truncated trajectory: the members before the cut are available.
  DcdFile whole(dims());
  const std::string cut = scratch + "/cut.dcd";
  std::string bytes = test::read_file(dims());
  bytes.resize(std::size_t(whole.first_frame_offset() + 20 * whole.frame_bytes() + 1000));
  test::write_file(cut, bytes);
  expect_input_error([&] { trajectory_members(adk_open(), cut, FrameSelection{}); }, cut, {"frame 20", "truncated"});
  EXPECT_EQ(trajectory_members(adk_open(), cut, FrameSelection::parse(":20")).size(), 20u);
}
