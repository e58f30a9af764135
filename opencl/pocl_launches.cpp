#include "opencl/pocl_launches.hpp"

#include <algorithm>
#include <array>
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

#include "opencl/error.hpp"

namespace surfdiff::ocl {

namespace {

using Size3 = std::array<std::size_t, 3>;

// The launches of one kernel name and local size (over every program and queue) now running,
// and whether one is being made alone.
struct Running {
  int count = 0;
  bool alone = false;
};

// The widest grids a program's kernel has been launched with at one local size: as PoCL 3.1
// measures it (the larger of the first two axes' global sizes and the third axis' local size
// squared) and as the largest global size of any axis (what a PoCL that measures the third
// axis like the others would use).
struct Widths {
  std::size_t pocl31 = 0, any_axis = 0;
};

std::mutex mutex;
std::condition_variable changed;  // a Running count fell, or a launch made alone ended
std::map<std::pair<std::string, Size3>, Running> running;             // mutex; nodes never erased
std::map<std::tuple<cl_program, std::string, Size3>, Widths> widths;  // mutex
std::size_t made_alone = 0;                                           // mutex

void CL_CALLBACK launch_ended(cl_event, cl_int, void* data) {
  {
    std::lock_guard<std::mutex> lock(mutex);
    --static_cast<Running*>(data)->count;
  }
  changed.notify_all();
}

void end_alone(Running& r) {
  {
    std::lock_guard<std::mutex> lock(mutex);
    r.alone = false;
  }
  changed.notify_all();
}

}  // namespace

void enqueue_on_pocl(cl_command_queue queue, cl_kernel k, cl_uint dims, const std::size_t* global,
                     const std::size_t* local) {
  cl_program program = nullptr;
  char name[256] = {0};
  check(clGetKernelInfo(k, CL_KERNEL_PROGRAM, sizeof program, &program, nullptr), "clGetKernelInfo(program)");
  check(clGetKernelInfo(k, CL_KERNEL_FUNCTION_NAME, sizeof name - 1, name, nullptr), "clGetKernelInfo(name)");
  Size3 g = {1, 1, 1}, l = {1, 1, 1};
  for (cl_uint a = 0; a < dims && a < 3; ++a) g[a] = global[a], l[a] = local[a];
  const Widths launch{std::max({g[0], g[1], l[2] * l[2]}), std::max({g[0], g[1], g[2]})};

  std::unique_lock<std::mutex> lock(mutex);
  Running& r = running[{name, l}];
  Widths& w = widths[{program, name, l}];
  changed.wait(lock, [&] { return !r.alone; });
  const bool alone = launch.pocl31 > w.pocl31 || launch.any_axis > w.any_axis;
  if (alone) {
    changed.wait(lock, [&] { return !r.alone && r.count == 0; });
    r.alone = true;
    ++made_alone;
    w.pocl31 = std::max(w.pocl31, launch.pocl31), w.any_axis = std::max(w.any_axis, launch.any_axis);
  }
  ++r.count;
  lock.unlock();

  cl_event e = nullptr;
  const cl_int err = clEnqueueNDRangeKernel(queue, k, dims, nullptr, global, local, 0, nullptr, &e);
  if (err != CL_SUCCESS) {
    launch_ended(nullptr, err, &r);
    if (alone) end_alone(r);
    throw Error("clEnqueueNDRangeKernel", err);
  }
  const cl_int registered = clSetEventCallback(e, CL_COMPLETE, &launch_ended, &r);
  if (alone || registered != CL_SUCCESS) {
    // PoCL has made its entry once the launch has run: the launches waiting may go on. This
    // wait is the driver's, counted by pocl_launches_made_alone, not by note_blocking_wait.
    const cl_int waited = clWaitForEvents(1, &e);
    if (registered != CL_SUCCESS) launch_ended(e, waited, &r);
    if (alone) end_alone(r);
  }
  clReleaseEvent(e);
}

void forget_pocl_program(cl_program program) {
  std::lock_guard<std::mutex> lock(mutex);
  for (auto it = widths.begin(); it != widths.end();)
    it = std::get<0>(it->first) == program ? widths.erase(it) : std::next(it);
}

std::size_t pocl_launches_made_alone() {
  std::lock_guard<std::mutex> lock(mutex);
  return made_alone;
}

}  // namespace surfdiff::ocl
