// Test hook: counts the blocking OpenCL calls (a blocking read or write, clFinish) a thread
// makes while it has a counter set. The graph's stage nodes set theirs while their body runs
// (PairStageNodes::blocking_waits): a device stage that only enqueues counts none. The one
// wait that is PoCL 3.1's, not surfdiff's (a launch wider than every earlier one of its kernel
// is made alone and waited for, opencl/pocl_launches.hpp), is counted by
// pocl_launches_made_alone instead: it happens a few times per kernel and process, not per pair.
#pragma once

#include <atomic>
#include <cstddef>

namespace surfdiff::ocl {

// Counts this thread's blocking calls into counter from now on; nullptr stops counting.
void count_blocking_waits_into(std::atomic<std::size_t>* counter);
// Called by every blocking call surfdiff's OpenCL layer makes.
void note_blocking_wait();

}  // namespace surfdiff::ocl
