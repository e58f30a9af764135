// OpenCL runtime: device discovery and choice, buffers, kernels built from shipped .cl files.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <CL/cl.h>

#include "opencl/error.hpp"

namespace surfdiff::ocl {

struct DeviceInfo {
  int index = -1;             // position in list_devices(), what --device N refers to
  std::string platform;       // platform name, e.g. "Portable Computing Language"
  std::string name;           // device name
  std::string vendor;
  std::string version;        // CL_DEVICE_VERSION
  std::string opencl_c;       // CL_DEVICE_OPENCL_C_VERSION
  bool gpu = false;
  std::uint64_t global_mem_bytes = 0;
  std::uint32_t compute_units = 0;
  std::uint32_t sub_units = 0;  // a sub-device of device `index` with this many units (--device N:k); 0: the whole device
  std::size_t max_work_group = 0;
  bool host_unified_memory = false;  // CL_DEVICE_HOST_UNIFIED_MEMORY: a CPU device, an integrated GPU
  std::size_t base_align_bytes = 0;  // CL_DEVICE_MEM_BASE_ADDR_ALIGN, in bytes
  cl_platform_id platform_id = nullptr;
  cl_device_id device_id = nullptr;
};

// Every device of every platform. Throws Error with an install hint when no platform exists.
std::vector<DeviceInfo> list_devices();

// "auto" (or ""): the first GPU, else the first device; "cpu"/"gpu": the first of that type;
// "N": device N of list_devices(). Also honours SURFDIFF_DEVICE when choice is "auto".
DeviceInfo choose_device(const std::string& choice);

// Several devices: "all" (every device), a comma-separated list of choose_device choices such as
// "0,2", or one choice (a list of one). SURFDIFF_DEVICE applies when choice is "auto" or "".
// "N:k" is a sub-device of device N with k of its compute units (clCreateSubDevices). Throws
// Error naming a device listed twice.
std::vector<DeviceInfo> choose_devices(const std::string& choice);

// Where kernel sources come from: SURFDIFF_KERNEL_DIR/<file> when that variable is set,
// otherwise the copy embedded in the binary.
std::string kernel_source(const std::string& file);

class Buffer {
public:
  Buffer() = default;
  Buffer(cl_mem mem, std::size_t bytes) : mem_(mem), bytes_(bytes) {}
  Buffer(Buffer&& o) noexcept : mem_(std::exchange(o.mem_, nullptr)), bytes_(o.bytes_) {}
  Buffer& operator=(Buffer&& o) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer();
  cl_mem get() const { return mem_; }
  std::size_t bytes() const { return bytes_; }

private:
  cl_mem mem_ = nullptr;
  std::size_t bytes_ = 0;
};

class Kernel {
public:
  Kernel() = default;
  explicit Kernel(cl_kernel k) : k_(k) {}
  Kernel(Kernel&& o) noexcept : k_(std::exchange(o.k_, nullptr)) {}
  Kernel& operator=(Kernel&& o) noexcept;
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;
  ~Kernel();
  cl_kernel get() const { return k_; }

  template <class T>
  Kernel& arg(cl_uint index, const T& value) {
    check(clSetKernelArg(k_, index, sizeof(T), &value), "clSetKernelArg");
    return *this;
  }
  Kernel& arg(cl_uint index, const Buffer& b) {
    cl_mem m = b.get();
    check(clSetKernelArg(k_, index, sizeof(cl_mem), &m), "clSetKernelArg(buffer)");
    return *this;
  }
  // Sets all arguments in order.
  template <class... Args>
  Kernel& args(const Args&... a) {
    cl_uint i = 0;
    (arg(i++, a), ...);
    return *this;
  }

private:
  cl_kernel k_ = nullptr;
};

// Shared per device: the cl_context and the cache of built programs (by file and options).
class Runtime;

// A device, its context and one in-order queue. Not thread-safe: give each concurrent user
// its own Context through fork(), which shares the device context and program cache.
class Context {
public:
  static std::shared_ptr<Context> create(const std::string& choice = "auto");
  // On that device, with a context, program cache and queue of its own.
  static std::shared_ptr<Context> create(const DeviceInfo& device);
  std::shared_ptr<Context> fork() const;
  ~Context();

  const DeviceInfo& device() const;
  cl_context context() const;
  cl_command_queue queue() const { return queue_; }

  Buffer buffer(std::size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE) const;
  // A buffer holding a copy of bytes at data, made when the buffer is (CL_MEM_COPY_HOST_PTR):
  // no command, no wait; data may go as soon as this returns.
  Buffer copy_of(const void* data, std::size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE) const;
  // A read-only buffer on the host memory at data itself (CL_MEM_USE_HOST_PTR, no copy) when the
  // device shares the host's memory and data is aligned to its base address alignment; else
  // copy_of. data must stay unchanged and alive until the buffer is released.
  Buffer view_of(const void* data, std::size_t bytes) const;
  // Whether b belongs to this context's cl_context (every fork of it shares its buffers).
  bool shares(const Buffer& b) const;
  template <class T>
  Buffer upload(const std::vector<T>& data, cl_mem_flags flags = CL_MEM_READ_WRITE) const {
    Buffer b = buffer(std::max<std::size_t>(1, data.size()) * sizeof(T), flags);
    if (!data.empty()) write(b, data.data(), data.size() * sizeof(T));
    return b;
  }
  template <class T>
  void download(const Buffer& b, std::vector<T>& out) const {
    if (!out.empty()) read(b, out.data(), out.size() * sizeof(T));
  }
  void write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset = 0) const;
  void read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset = 0) const;
  void fill_zero(const Buffer& b) const;
  void fill_zero(const Buffer& b, std::size_t offset, std::size_t bytes) const;  // multiples of 4

  // A kernel from one of the shipped .cl files; the program is built once per (file, options).
  Kernel kernel(const std::string& file, const std::string& name,
                const std::string& options = "") const;
  // A kernel from source text (tests, user-supplied kernels). A failed build throws Error
  // whose message holds the compiler's log.
  Kernel kernel_from_source(const std::string& label, const std::string& source,
                            const std::string& name, const std::string& options = "") const;

  // 1D launch over n items with an explicit local size; the global size is rounded up to a
  // multiple of local, so kernels must test their index against n.
  void launch(const Kernel& k, std::size_t n, std::size_t local = 64) const;
  // 3D launch over (nx, ny, nz), rounded up per axis to the local size.
  void launch3d(const Kernel& k, const std::size_t n[3], const std::size_t local[3]) const;
  void finish() const;
  // Builds (or loads from the program cache) every program surfdiff's kernels need, so that no
  // phase pays for it later; returns the wall time it took, ms.
  double warm_programs() const;

private:
  Context(std::shared_ptr<Runtime> rt);
  void enqueue_kernel(const Kernel& k, cl_uint dims, const std::size_t* global, const std::size_t* local) const;
  std::shared_ptr<Runtime> rt_;
  cl_command_queue queue_ = nullptr;
};

}  // namespace surfdiff::ocl
