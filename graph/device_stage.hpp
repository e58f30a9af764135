// What the member and the pair stages' device nodes share (graph/stage_nodes.cpp and
// member_stage_nodes.cpp): the blocking-wait counter, a walk driven from the completion thread,
// and the lease/gateway protocol of an async_node body. Internal to graph/.
#pragma once

#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "graph/completion_thread.hpp"
#include "graph/context_pool.hpp"
#include "graph/stage_nodes.hpp"
#include "graph/trace.hpp"
#include "opencl/blocking_waits.hpp"
#include "opencl/error.hpp"

namespace surfdiff::detail {

// Counts this thread's blocking OpenCL calls into a stage's counter while it lives.
struct CountBlockingWaits {
  explicit CountBlockingWaits(std::atomic<std::size_t>& c) { ocl::count_blocking_waits_into(&c); }
  ~CountBlockingWaits() { ocl::count_blocking_waits_into(nullptr); }
};

// Drives a walk (ocl::MapWalk, ocl::RegularisationWalk: start(), then advance() after each
// event until it returns nullptr) from the completion thread: each completed event either
// enqueues the next launch or ends the walk with done (its error, if any) there.
using WalkDone = std::function<void(std::exception_ptr)>;
template <class Walk>
void drive_walk(CompletionThread& completion, std::shared_ptr<Walk> walk, cl_event e, const WalkDone& done,
                const std::string& what) {
  if (!e) {
    done(nullptr);
    return;
  }
  completion.when_complete(e, [&completion, walk, done, what](cl_int status) {
    if (status != CL_COMPLETE) {
      done(std::make_exception_ptr(std::runtime_error(what + " failed: " + ocl::error_name(status))));
      return;
    }
    cl_event next = nullptr;
    try {
      next = walk->advance();
    } catch (...) {
      done(std::current_exception());
      return;
    }
    drive_walk(completion, walk, next, done, what);
  });
}

// Leases a queue of pool and reserves the gateway, then start(lease, finish): the device work
// is started, and finish(msg), called once it completes (on the completion thread), records
// the stage's span on device's track, puts msg on and releases the reservation. An exception
// from start is rethrown after the reservation is released.
template <class Msg, class Gateway>
void start_on_device(Gateway& gateway, ContextPool& pool, Trace* trace, int device, const std::string& name,
                     std::string (*label)(const Msg&),
                     const std::function<void(std::shared_ptr<ContextPool::Lease>, std::function<void(Msg)>)>& start) {
  std::shared_ptr<ContextPool::Lease> lease(new ContextPool::Lease(pool.acquire()));
  const double t0_us = trace ? trace->now_us() : 0;
  gateway.reserve_wait();
  try {
    start(lease, [&gateway, lease, t0_us, name, trace, device, label](Msg done) {
      if (trace) trace->device_span(device, lease->get()->device().name, name.c_str(), label(done), t0_us, trace->now_us());
      gateway.try_put(done);
      gateway.release_wait();
    });
  } catch (...) {
    gateway.release_wait();
    throw;
  }
}

// The count of stage `name` among stages (blocking_waits()); what: "member" or "pair".
inline std::size_t waits_of(const std::vector<StageInfo>& stages,
                            const std::vector<std::unique_ptr<std::atomic<std::size_t>>>& waits,
                            const std::string& name, const char* what) {
  for (std::size_t k = 0; k < stages.size(); ++k)
    if (stages[k].name == name) return waits[k]->load();
  throw std::invalid_argument(std::string("no ") + what + " stage '" + name + "'");
}

}  // namespace surfdiff::detail
