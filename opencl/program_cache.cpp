#include "opencl/program_cache.hpp"

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace surfdiff::ocl {

namespace {

std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

std::uint64_t fnv1a(const std::string& s, std::uint64_t h) { return fnv1a(s.data(), s.size() + 1, h); }

std::string device_text(cl_device_id device, cl_device_info what) {
  std::size_t n = 0;
  if (clGetDeviceInfo(device, what, 0, nullptr, &n) != CL_SUCCESS || n == 0) return "";
  std::string s(n, '\0');
  clGetDeviceInfo(device, what, n, s.data(), nullptr);
  return s;
}

std::string platform_text(cl_device_id device) {
  cl_platform_id platform = nullptr;
  if (clGetDeviceInfo(device, CL_DEVICE_PLATFORM, sizeof platform, &platform, nullptr) != CL_SUCCESS) return "";
  std::size_t n = 0;
  if (clGetPlatformInfo(platform, CL_PLATFORM_VERSION, 0, nullptr, &n) != CL_SUCCESS || n == 0) return "";
  std::string s(n, '\0');
  clGetPlatformInfo(platform, CL_PLATFORM_VERSION, n, s.data(), nullptr);
  return s;
}

}  // namespace

std::string program_cache_dir() {
  if (const char* e = std::getenv("SURFDIFF_KERNEL_CACHE"); e && *e) {
    const std::string v = e;
    return v == "0" || v == "off" ? std::string() : v;
  }
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/surfdiff/kernels";
  if (const char* home = std::getenv("HOME"); home && *home) return std::string(home) + "/.cache/surfdiff/kernels";
  return "";
}

std::string program_cache_path(cl_device_id device, const std::string& options, const std::string& source) {
  const std::string dir = program_cache_dir();
  if (dir.empty()) return "";
  std::uint64_t h = fnv1a(platform_text(device), 1469598103934665603ull);
  for (cl_device_info what : {CL_DEVICE_NAME, CL_DEVICE_VENDOR, CL_DEVICE_VERSION, CL_DRIVER_VERSION})
    h = fnv1a(device_text(device, what), h);
  h = fnv1a(options, h);
  h = fnv1a(source, h);
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.bin", static_cast<unsigned long long>(h));
  return dir + "/" + name;
}

cl_program load_cached_program(cl_context context, cl_device_id device, const std::string& path,
                               const std::string& options) {
  if (path.empty()) return nullptr;
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() <= sizeof(std::uint64_t)) return nullptr;
  const std::size_t n = bytes.size() - sizeof(std::uint64_t);
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + n, sizeof stored);
  if (stored != fnv1a(bytes.data(), n)) return nullptr;
  const unsigned char* binary = bytes.data();
  cl_int status = CL_SUCCESS, err = CL_SUCCESS;
  cl_program prog = clCreateProgramWithBinary(context, 1, &device, &n, &binary, &status, &err);
  if (err != CL_SUCCESS || status != CL_SUCCESS || !prog) {
    if (prog) clReleaseProgram(prog);
    return nullptr;
  }
  if (clBuildProgram(prog, 1, &device, options.c_str(), nullptr, nullptr) != CL_SUCCESS) {
    clReleaseProgram(prog);
    return nullptr;
  }
  return prog;
}

void store_cached_program(cl_program prog, const std::string& path) {
  if (path.empty()) return;
  std::size_t n = 0;
  if (clGetProgramInfo(prog, CL_PROGRAM_BINARY_SIZES, sizeof n, &n, nullptr) != CL_SUCCESS || n == 0) return;
  std::vector<unsigned char> binary(n);
  unsigned char* out = binary.data();
  if (clGetProgramInfo(prog, CL_PROGRAM_BINARIES, sizeof out, &out, nullptr) != CL_SUCCESS) return;
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    const std::uint64_t sum = fnv1a(binary.data(), n);
    f.write(reinterpret_cast<const char*>(binary.data()), std::streamsize(n));
    f.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    if (!f.flush()) {
      f.close();
      std::filesystem::remove(tmp, ec);
      return;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace surfdiff::ocl
