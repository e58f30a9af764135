// libFuzzer target: XtcFile on arbitrary bytes as a XTC trajectory, every complete frame decoded.
#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "fuzz/fuzz_support.hpp"  // for input_file, expect_clean
#include "nodes/xtc.hpp"          // for XtcFile
#include "nodes/trajectory.hpp"   // for read_trajectory

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = surfdiff::fuzz::input_file(data, size, ".xtc");
  surfdiff::fuzz::expect_clean([&] {
    surfdiff::XtcFile file(path);
    // Frames are checked one by one: a damaged frame must not hide the others' checks.
    const std::size_t n = std::min<std::size_t>(file.frames(), 64);
    for (std::size_t f = 0; f <= n; ++f) {
      surfdiff::fuzz::expect_clean([&] {
        const std::vector<surfdiff::Vec3> x = file.read_frame(f);
        if (f == file.frames() || x.size() != file.atoms()) std::abort();  // past the end must throw
        for (const surfdiff::Vec3& p : x)
          if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
      });
    }
  });
  // The dispatch and frame selection used by the ensemble command.
  surfdiff::fuzz::expect_clean([&] {
    const surfdiff::TrajectoryFrames t = surfdiff::read_trajectory(path, surfdiff::FrameSelection{0, -1, 3});
    if (t.coordinates.size() != t.frame_numbers.size()) std::abort();
  });
  return 0;
}
