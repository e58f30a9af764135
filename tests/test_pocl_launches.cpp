// PoCL 3.1's work-group function cache under concurrent launches (opencl/pocl_launches.hpp):
// several queues of one device launching one kernel with ever wider grids, which aborted the
// process in PoCL's pocl_release_dlhandle_cache every time before launches that may add an
// entry were made alone.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "opencl/context.hpp"
#include "opencl/pocl_launches.hpp"

using namespace surfdiff;

namespace {

const char* kBump =
    "__kernel void bump(__global uint* a, uint n) { const size_t g = get_global_id(0); if (g < n) atomic_inc(a + g); }";

}  // namespace

// Four queues, 150 launches each, every round wider than the last on some queue: all run, and
// every node was bumped once per launch that covered it (the counts are checked, not only that
// the process lives).
TEST(PoclLaunches, QueuesLaunchingEverWiderGridsAtOnceDoNotAbort) {
  const std::shared_ptr<ocl::Context> base = ocl::Context::create("auto");
  if (base->device().platform != "Portable Computing Language") GTEST_SKIP() << "not PoCL";
  constexpr int kQueues = 4, kRounds = 150;
  constexpr std::size_t kNodes = 64 * (1 + kQueues * kRounds * 3);
  ocl::Buffer counts = base->buffer(kNodes * sizeof(cl_uint));
  base->fill_zero(counts);
  base->finish();
  const std::size_t alone_before = ocl::pocl_launches_made_alone();
  std::atomic<std::size_t> next_width{64};
  std::vector<std::vector<std::size_t>> widths(kQueues);
  std::vector<std::thread> threads;
  for (int q = 0; q < kQueues; ++q)
    threads.emplace_back([&, q] {
      const std::shared_ptr<ocl::Context> ctx = base->fork();
      ocl::Kernel bump = ctx->kernel_from_source("pocl_launches_test", kBump, "bump");
      for (int r = 0; r < kRounds; ++r) {
        const std::size_t n = next_width.fetch_add(64 * std::size_t(1 + (r + q) % 3));
        bump.args(counts, cl_uint(n));
        ctx->launch(bump, n, 64);
        widths[q].push_back(n);
      }
      ctx->finish();
    });
  for (std::thread& t : threads) t.join();
  std::vector<cl_uint> got(kNodes);
  base->read(counts, got.data(), kNodes * sizeof(cl_uint));
  std::vector<cl_uint> want(kNodes, 0);
  for (const auto& w : widths)
    for (std::size_t n : w)
      for (std::size_t i = 0; i < n; ++i) ++want[i];
  EXPECT_EQ(got, want);
  // Nearly every launch was wider than all before it (of this program on its queue's thread or
  // another's), so nearly all were made alone.
  EXPECT_GT(ocl::pocl_launches_made_alone() - alone_before, std::size_t(kRounds));
}
