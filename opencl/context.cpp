#include "opencl/context.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

#include "opencl/blocking_waits.hpp"
#include "opencl/embedded_kernels.hpp"
#include "opencl/pocl_launches.hpp"
#include "opencl/program_cache.hpp"

namespace surfdiff::ocl {

namespace {

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  std::size_t n = 0;
  clGetPlatformInfo(p, what, 0, nullptr, &n);
  std::string s(n, '\0');
  clGetPlatformInfo(p, what, n, s.data(), nullptr);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::string device_string(cl_device_id d, cl_device_info what) {
  std::size_t n = 0;
  clGetDeviceInfo(d, what, 0, nullptr, &n);
  std::string s(n, '\0');
  clGetDeviceInfo(d, what, n, s.data(), nullptr);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template <class T>
T device_value(cl_device_id d, cl_device_info what) {
  T v{};
  clGetDeviceInfo(d, what, sizeof(T), &v, nullptr);
  return v;
}

// Options every program is built with, before the launcher's own (tests/kernel_gpu_targets.py
// reads them from here to compile the kernels for GPU targets with the same options).
const char kBaseBuildOptions[] = "-cl-std=CL1.2";

const char* const kNoPlatformHint =
    "no OpenCL platform found; install an OpenCL driver, e.g. 'apt-get install "
    "pocl-opencl-icd' for the CPU";

}  // namespace

std::vector<DeviceInfo> list_devices() {
  cl_uint np = 0;
  cl_int err = clGetPlatformIDs(0, nullptr, &np);
  if (err == -1001 /* CL_PLATFORM_NOT_FOUND_KHR */ || (err == CL_SUCCESS && np == 0))
    throw Error(kNoPlatformHint);
  check(err, "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(np);
  check(clGetPlatformIDs(np, platforms.data(), nullptr), "clGetPlatformIDs");

  std::vector<DeviceInfo> out;
  for (cl_platform_id p : platforms) {
    cl_uint nd = 0;
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS || nd == 0) continue;
    std::vector<cl_device_id> devs(nd);
    check(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, nd, devs.data(), nullptr), "clGetDeviceIDs");
    for (cl_device_id d : devs) {
      DeviceInfo info;
      info.index = static_cast<int>(out.size());
      info.platform = platform_string(p, CL_PLATFORM_NAME);
      info.name = device_string(d, CL_DEVICE_NAME);
      info.vendor = device_string(d, CL_DEVICE_VENDOR);
      info.version = device_string(d, CL_DEVICE_VERSION);
      info.opencl_c = device_string(d, CL_DEVICE_OPENCL_C_VERSION);
      info.gpu = (device_value<cl_device_type>(d, CL_DEVICE_TYPE) & CL_DEVICE_TYPE_GPU) != 0;
      info.global_mem_bytes = device_value<cl_ulong>(d, CL_DEVICE_GLOBAL_MEM_SIZE);
      info.compute_units = device_value<cl_uint>(d, CL_DEVICE_MAX_COMPUTE_UNITS);
      info.max_work_group = device_value<std::size_t>(d, CL_DEVICE_MAX_WORK_GROUP_SIZE);
      info.host_unified_memory = device_value<cl_bool>(d, CL_DEVICE_HOST_UNIFIED_MEMORY) == CL_TRUE;
      info.base_align_bytes = device_value<cl_uint>(d, CL_DEVICE_MEM_BASE_ADDR_ALIGN) / 8;
      info.platform_id = p;
      info.device_id = d;
      out.push_back(std::move(info));
    }
  }
  if (out.empty()) throw Error(kNoPlatformHint);
  return out;
}

DeviceInfo choose_device(const std::string& choice_in) {
  std::string choice = choice_in;
  if (choice.empty() || choice == "auto") {
    const char* env = std::getenv("SURFDIFF_DEVICE");
    choice = env && *env ? env : "auto";
  }
  const std::vector<DeviceInfo> all = list_devices();
  if (choice == "auto") {
    for (const DeviceInfo& d : all)
      if (d.gpu) return d;
    return all.front();
  }
  if (choice == "cpu" || choice == "gpu") {
    for (const DeviceInfo& d : all)
      if (d.gpu == (choice == "gpu")) return d;
    throw Error("--device " + choice + ": no " + choice + " device found (see 'surfdiff devices')");
  }
  char* end = nullptr;
  long n = std::strtol(choice.c_str(), &end, 10);
  if (end == choice.c_str() || *end != '\0')
    throw Error("--device '" + choice + "': expected cpu, gpu, auto or a device number");
  if (n < 0 || n >= static_cast<long>(all.size()))
    throw Error("--device " + choice + ": there are " + std::to_string(all.size()) +
                " devices (see 'surfdiff devices')");
  return all[static_cast<std::size_t>(n)];
}

namespace {

// "N:k": a sub-device of device N with k of its compute units (clCreateSubDevices, partition
// by counts), e.g. to run a slower device beside its parent.
DeviceInfo sub_device(const std::string& part) {
  const std::size_t colon = part.find(':');
  DeviceInfo d = choose_device(part.substr(0, colon));
  const std::string units_text = part.substr(colon + 1);
  char* end = nullptr;
  const long units = std::strtol(units_text.c_str(), &end, 10);
  if (units_text.empty() || *end || units < 1 || std::uint32_t(units) > d.compute_units)
    throw Error("--device " + part + ": expected N:k with 1 <= k <= " + std::to_string(d.compute_units) +
                " compute units of device " + std::to_string(d.index));
  const cl_device_partition_property props[] = {CL_DEVICE_PARTITION_BY_COUNTS, cl_device_partition_property(units),
                                                CL_DEVICE_PARTITION_BY_COUNTS_LIST_END, 0};
  cl_device_id sub = nullptr;
  cl_uint made = 0;
  const cl_int err = clCreateSubDevices(d.device_id, props, 1, &sub, &made);
  if (err != CL_SUCCESS || made != 1)
    throw Error("--device " + part + ": device " + std::to_string(d.index) + " cannot be partitioned", err);
  d.device_id = sub;  // held for the process's life, as the parent is
  d.compute_units = std::uint32_t(units);
  d.sub_units = std::uint32_t(units);
  d.name += " (" + std::to_string(units) + " compute units)";
  return d;
}

}  // namespace

std::vector<DeviceInfo> choose_devices(const std::string& choice_in) {
  std::string choice = choice_in;
  if (choice.empty() || choice == "auto") {
    const char* env = std::getenv("SURFDIFF_DEVICE");
    choice = env && *env ? env : "auto";
  }
  if (choice == "all") return list_devices();
  std::vector<DeviceInfo> out;
  std::stringstream parts(choice);
  std::string part;
  while (std::getline(parts, part, ',')) {
    DeviceInfo d = part.find(':') != std::string::npos ? sub_device(part) : choose_device(part.empty() ? "?" : part);
    for (const DeviceInfo& o : out)
      if (o.index == d.index && o.sub_units == d.sub_units) throw Error("--device " + choice + ": device " + std::to_string(d.index) + " is listed twice");
    out.push_back(std::move(d));
  }
  if (out.empty()) throw Error("--device '" + choice + "': no device named");
  return out;
}

std::string kernel_source(const std::string& file) {
  if (const char* dir = std::getenv("SURFDIFF_KERNEL_DIR"); dir && *dir) {
    const std::string path = std::string(dir) + "/" + file;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot read kernel source (SURFDIFF_KERNEL_DIR is set)");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  for (const EmbeddedKernel& k : embedded_kernels())
    if (file == k.file) return k.source;
  throw Error("kernel source '" + file + "' is not built into this binary");
}

namespace {
thread_local std::atomic<std::size_t>* blocking_wait_counter = nullptr;
}

void count_blocking_waits_into(std::atomic<std::size_t>* counter) { blocking_wait_counter = counter; }
void note_blocking_wait() {
  if (blocking_wait_counter) ++*blocking_wait_counter;
}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    if (mem_) clReleaseMemObject(mem_);
    mem_ = std::exchange(o.mem_, nullptr);
    bytes_ = o.bytes_;
  }
  return *this;
}
Buffer::~Buffer() {
  if (mem_) clReleaseMemObject(mem_);
}

Kernel& Kernel::operator=(Kernel&& o) noexcept {
  if (this != &o) {
    if (k_) clReleaseKernel(k_);
    k_ = std::exchange(o.k_, nullptr);
  }
  return *this;
}
Kernel::~Kernel() {
  if (k_) clReleaseKernel(k_);
}

class Runtime {
public:
  explicit Runtime(DeviceInfo d)
      : device(std::move(d)), pocl(device.platform == "Portable Computing Language") {
    cl_int err = CL_SUCCESS;
    const cl_context_properties props[] = {
        CL_CONTEXT_PLATFORM, reinterpret_cast<cl_context_properties>(device.platform_id), 0};
    context = clCreateContext(props, 1, &device.device_id, nullptr, nullptr, &err);
    check(err, ("clCreateContext(" + device.name + ")").c_str());
  }
  ~Runtime() {
    for (auto& [key, prog] : programs) {
      if (pocl) forget_pocl_program(prog);
      clReleaseProgram(prog);
    }
    if (context) clReleaseContext(context);
  }
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Builds (once) and returns the program for (label, options). Thread-safe.
  cl_program program(const std::string& label, const std::string& source,
                     const std::string& options) {
    std::lock_guard<std::mutex> lock(mutex);
    const auto key = std::make_pair(label + "\n" + source, options);
    if (auto it = programs.find(key); it != programs.end()) return it->second;

    const std::string opts = std::string(kBaseBuildOptions) + " " + options;
    const std::string cached = program_cache_path(device.device_id, opts, source);
    if (cl_program prog = load_cached_program(context, device.device_id, cached, opts)) {
      programs.emplace(key, prog);
      return prog;
    }
    cl_int err = CL_SUCCESS;
    const char* text = source.c_str();
    const std::size_t len = source.size();
    cl_program prog = clCreateProgramWithSource(context, 1, &text, &len, &err);
    check(err, ("clCreateProgramWithSource(" + label + ")").c_str());
    err = clBuildProgram(prog, 1, &device.device_id, opts.c_str(), nullptr, nullptr);
    if (err != CL_SUCCESS) {
      std::size_t n = 0;
      clGetProgramBuildInfo(prog, device.device_id, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
      std::string log(n, '\0');
      clGetProgramBuildInfo(prog, device.device_id, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
      while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
      clReleaseProgram(prog);
      throw Error("building OpenCL program " + label + " for " + device.name + " failed (" +
                  error_name(err) + "); build log:\n" + log);
    }
    store_cached_program(prog, cached);
    programs.emplace(key, prog);
    return prog;
  }

  DeviceInfo device;
  const bool pocl;  // launches go through enqueue_on_pocl (opencl/pocl_launches.hpp)
  cl_context context = nullptr;
  std::mutex mutex;
  std::map<std::pair<std::string, std::string>, cl_program> programs;
};

Context::Context(std::shared_ptr<Runtime> rt) : rt_(std::move(rt)) {
  cl_int err = CL_SUCCESS;
  queue_ = clCreateCommandQueue(rt_->context, rt_->device.device_id, 0, &err);
  check(err, "clCreateCommandQueue");
}

Context::~Context() {
  if (queue_) clReleaseCommandQueue(queue_);
}

std::shared_ptr<Context> Context::create(const std::string& choice) {
  auto rt = std::make_shared<Runtime>(choose_device(choice));
  return std::shared_ptr<Context>(new Context(std::move(rt)));
}

std::shared_ptr<Context> Context::create(const DeviceInfo& device) {
  return std::shared_ptr<Context>(new Context(std::make_shared<Runtime>(device)));
}

std::shared_ptr<Context> Context::fork() const { return std::shared_ptr<Context>(new Context(rt_)); }

const DeviceInfo& Context::device() const { return rt_->device; }
cl_context Context::context() const { return rt_->context; }

Buffer Context::buffer(std::size_t bytes, cl_mem_flags flags) const {
  cl_int err = CL_SUCCESS;
  cl_mem m = clCreateBuffer(rt_->context, flags, std::max<std::size_t>(bytes, 4), nullptr, &err);
  check(err, ("clCreateBuffer(" + std::to_string(bytes) + " bytes)").c_str());
  return Buffer(m, bytes);
}

Buffer Context::copy_of(const void* data, std::size_t bytes, cl_mem_flags flags) const {
  if (bytes == 0) return buffer(0, flags);
  cl_int err = CL_SUCCESS;
  cl_mem m = clCreateBuffer(rt_->context, flags | CL_MEM_COPY_HOST_PTR, bytes, const_cast<void*>(data), &err);
  check(err, ("clCreateBuffer(" + std::to_string(bytes) + " bytes, copied)").c_str());
  return Buffer(m, bytes);
}

Buffer Context::view_of(const void* data, std::size_t bytes) const {
  const DeviceInfo& d = device();
  const bool aligned = d.base_align_bytes > 0 && reinterpret_cast<std::uintptr_t>(data) % d.base_align_bytes == 0;
  if (bytes == 0 || !d.host_unified_memory || !aligned) return copy_of(data, bytes, CL_MEM_READ_ONLY);
  cl_int err = CL_SUCCESS;
  cl_mem m = clCreateBuffer(rt_->context, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, bytes, const_cast<void*>(data), &err);
  check(err, ("clCreateBuffer(" + std::to_string(bytes) + " bytes, on the host's)").c_str());
  return Buffer(m, bytes);
}

bool Context::shares(const Buffer& b) const {
  cl_context c = nullptr;
  return b.get() && clGetMemObjectInfo(b.get(), CL_MEM_CONTEXT, sizeof c, &c, nullptr) == CL_SUCCESS &&
         c == rt_->context;
}

void Context::write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset) const {
  note_blocking_wait();
  check(clEnqueueWriteBuffer(queue_, b.get(), CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
        "clEnqueueWriteBuffer");
}

void Context::read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset) const {
  note_blocking_wait();
  check(clEnqueueReadBuffer(queue_, b.get(), CL_TRUE, offset, bytes, data, 0, nullptr, nullptr),
        "clEnqueueReadBuffer");
}

void Context::fill_zero(const Buffer& b) const {
  const cl_uint zero = 0;
  check(clEnqueueFillBuffer(queue_, b.get(), &zero, sizeof(zero), 0, b.bytes() / 4 * 4, 0, nullptr,
                            nullptr),
        "clEnqueueFillBuffer");
}

void Context::fill_zero(const Buffer& b, std::size_t offset, std::size_t bytes) const {
  if (bytes == 0) return;
  const cl_uint zero = 0;
  check(clEnqueueFillBuffer(queue_, b.get(), &zero, sizeof(zero), offset, bytes, 0, nullptr, nullptr),
        "clEnqueueFillBuffer");
}

Kernel Context::kernel(const std::string& file, const std::string& name,
                       const std::string& options) const {
  return kernel_from_source(file, kernel_source(file), name, options);
}

Kernel Context::kernel_from_source(const std::string& label, const std::string& source,
                                   const std::string& name, const std::string& options) const {
  cl_program prog = rt_->program(label, source, options);
  cl_int err = CL_SUCCESS;
  cl_kernel k = clCreateKernel(prog, name.c_str(), &err);
  check(err, ("clCreateKernel(" + label + ":" + name + ")").c_str());
  return Kernel(k);
}

namespace {

// Test hook: SURFDIFF_FAIL_DEVICE=N makes every kernel launch on device N (list_devices'
// numbering) fail with CL_OUT_OF_RESOURCES, as a broken device or driver would; the tests use
// it to show that the other devices finish the run.
void fail_if_injected(const DeviceInfo& d) {
  static const int failing = [] {
    const char* e = std::getenv("SURFDIFF_FAIL_DEVICE");
    return e && *e ? std::atoi(e) : -1;
  }();
  if (d.index == failing)
    throw Error("clEnqueueNDRangeKernel on device " + std::to_string(d.index) + " (failure injected by SURFDIFF_FAIL_DEVICE)",
                CL_OUT_OF_RESOURCES);
}

}  // namespace

void Context::launch(const Kernel& k, std::size_t n, std::size_t local) const {
  if (n == 0) return;
  fail_if_injected(rt_->device);
  const std::size_t global = (n + local - 1) / local * local;
  enqueue_kernel(k, 1, &global, &local);
}

void Context::launch3d(const Kernel& k, const std::size_t n[3], const std::size_t local[3]) const {
  std::size_t global[3];
  for (int a = 0; a < 3; ++a) {
    if (n[a] == 0) return;
    global[a] = (n[a] + local[a] - 1) / local[a] * local[a];
  }
  fail_if_injected(rt_->device);
  enqueue_kernel(k, 3, global, local);
}

void Context::enqueue_kernel(const Kernel& k, cl_uint dims, const std::size_t* global, const std::size_t* local) const {
  const char* what = dims == 1 ? "clEnqueueNDRangeKernel" : "clEnqueueNDRangeKernel(3d)";
  if (rt_->pocl) {
    enqueue_on_pocl(queue_, k.get(), dims, global, local);
    return;
  }
  check(clEnqueueNDRangeKernel(queue_, k.get(), dims, nullptr, global, local, 0, nullptr, nullptr), what);
}

double Context::warm_programs() const {
  const auto t0 = std::chrono::steady_clock::now();
  for (const EmbeddedKernel& k : embedded_kernels()) rt_->program(k.file, kernel_source(k.file), "");
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void Context::finish() const {
  note_blocking_wait();
  check(clFinish(queue_), "clFinish");
}

}  // namespace surfdiff::ocl
