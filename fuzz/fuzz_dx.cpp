// libFuzzer target: parse_opendx() on arbitrary text, then sampling the map it returns.
#include <cmath>
#include <cstdlib>
#include <string>

#include "fuzz/fuzz_support.hpp"  // for expect_clean
#include "nodes/opendx.hpp"       // for parse_opendx, GridMap

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  surfdiff::fuzz::expect_clean([&] {
    const surfdiff::GridMap m = surfdiff::parse_opendx(text, "fuzz.dx");
    if (m.nx < 2 || m.ny < 2 || m.nz < 2 || !(m.delta.x > 0) || !(m.delta.y > 0) || !(m.delta.z > 0) ||
        m.values.size() != std::size_t(m.nx) * std::size_t(m.ny) * std::size_t(m.nz))
      std::abort();
    // Corners, the centre, and points just outside: inside gives a value, outside NaN.
    const surfdiff::Vec3 lo = m.origin, hi = m.upper();
    const surfdiff::Vec3 mid = (lo + hi) * 0.5f;
    (void)m.sample(lo);
    (void)m.sample(hi);
    (void)m.sample(mid);
    // Two spacings beyond the last node on x must be outside (checked where float rounding of
    // the node positions is far below a spacing).
    if (std::fabs(lo.x) < 1e5f && std::fabs(hi.x) < 1e5f && m.delta.x >= 1e-2f) {
      const surfdiff::Vec3 outside(hi.x + 2 * m.delta.x, mid.y, mid.z);
      if (m.contains(outside) || !std::isnan(m.sample(outside))) std::abort();
    }
  });
  return 0;
}
