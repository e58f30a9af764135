// The OpenCL runtime layer: device choice, error names, build logs, missing platforms.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "graph/pair_chain.hpp"
#include "nodes/aligned_allocator.hpp"
#include "opencl/context.hpp"
#include "test_support.hpp"

using namespace surfdiff;

TEST(OpenCL, ListsDevicesAndChoosesByTypeOrNumber) {
  const auto all = ocl::list_devices();
  ASSERT_FALSE(all.empty());
  for (std::size_t i = 0; i < all.size(); ++i) EXPECT_EQ(all[i].index, int(i));
  EXPECT_EQ(ocl::choose_device("0").device_id, all[0].device_id);
  bool has_cpu = false, has_gpu = false;
  for (const auto& d : all) (d.gpu ? has_gpu : has_cpu) = true;
  if (has_cpu) {
    EXPECT_FALSE(ocl::choose_device("cpu").gpu);
  }
  if (!has_gpu) {
    try {
      ocl::choose_device("gpu");
      ADD_FAILURE() << "expected an error";
    } catch (const ocl::Error& e) {
      EXPECT_NE(std::string(e.what()).find("no gpu device"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ocl::choose_device("99"), ocl::Error);
  EXPECT_THROW(ocl::choose_device("fast"), ocl::Error);
}

TEST(OpenCL, ErrorCodesHaveNames) {
  EXPECT_EQ(ocl::error_name(CL_OUT_OF_RESOURCES), "CL_OUT_OF_RESOURCES");
  EXPECT_EQ(ocl::error_name(CL_INVALID_WORK_GROUP_SIZE), "CL_INVALID_WORK_GROUP_SIZE");
  EXPECT_EQ(ocl::error_name(-9999), "CL_UNKNOWN_ERROR(-9999)");
  EXPECT_STREQ(ocl::Error("clFinish", CL_OUT_OF_HOST_MEMORY).what(), "clFinish: CL_OUT_OF_HOST_MEMORY");
}

TEST(OpenCL, AKernelThatFailsToBuildShowsTheCompilerLog) {
  auto ctx = ocl::Context::create("auto");
  try {
    ctx->kernel_from_source("broken.cl", "__kernel void k(__global float* a) { a[0] = undeclared_thing; }", "k");
    ADD_FAILURE() << "expected a build failure";
  } catch (const ocl::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken.cl"), std::string::npos) << what;
    EXPECT_NE(what.find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << what;
    EXPECT_NE(what.find("undeclared_thing"), std::string::npos) << what;  // from the log
  }
}

TEST(OpenCL, KernelsRunAndProgramsAreCachedPerOptions) {
  auto ctx = ocl::Context::create("auto");
  const char* src = "__kernel void scale(__global float* a, float s, int n) {"
                    " int i = get_global_id(0); if (i >= n) return; a[i] *= s * FACTOR; }";
  std::vector<float> v(1000);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(i);
  ocl::Buffer b = ctx->upload(v);
  ocl::Kernel k = ctx->kernel_from_source("scale.cl", src, "scale", "-DFACTOR=2.0f");
  k.args(b, 1.5f, int(v.size()));
  ctx->launch(k, v.size(), 64);  // 1000 is not a multiple of 64: the guard matters
  ctx->download(b, v);
  EXPECT_FLOAT_EQ(v[999], 999.0f * 3.0f);
  // A forked context shares the device and the program cache, with its own queue.
  auto other = ctx->fork();
  EXPECT_NE(other->queue(), ctx->queue());
  EXPECT_EQ(other->context(), ctx->context());
}

// A read-only view of host memory: in place (CL_MEM_USE_HOST_PTR at the host's own address) on
// a device that shares the host's memory when the data is aligned as the device asks, a copy
// otherwise; a kernel reads the same values either way.
TEST(OpenCL, AViewOfHostMemoryIsInPlaceOnlyWhereTheDeviceSharesItAndTheDataIsAligned) {
  auto ctx = ocl::Context::create("auto");
  const ocl::DeviceInfo& d = ctx->device();
  ASSERT_GT(d.base_align_bytes, 0u);
  DeviceFloats aligned(4099);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(aligned.data()) % DeviceAlignedAllocator<float>::kAlignment, 0u);
  for (std::size_t i = 0; i < aligned.size(); ++i) aligned[i] = float(i) * 0.5f;
  const std::vector<float> expected(aligned.begin() + 1, aligned.end());
  const char* src = "__kernel void twice(__global const float* a, __global float* b, int n) {"
                    " int i = get_global_id(0); if (i >= n) return; b[i] = 2.0f * a[i]; }";
  ocl::Kernel k = ctx->kernel_from_source("twice.cl", src, "twice");
  const auto doubled = [&](const ocl::Buffer& in, std::size_t n) {
    ocl::Buffer out = ctx->buffer(n * sizeof(float));
    k.args(in, out, int(n));
    ctx->launch(k, n, 64);
    std::vector<float> r(n);
    ctx->download(out, r);
    return r;
  };
  const auto in_place = [](const ocl::Buffer& b, const void* at) {
    cl_mem_flags flags = 0;
    void* host = nullptr;
    EXPECT_EQ(clGetMemObjectInfo(b.get(), CL_MEM_FLAGS, sizeof flags, &flags, nullptr), CL_SUCCESS);
    EXPECT_EQ(clGetMemObjectInfo(b.get(), CL_MEM_HOST_PTR, sizeof host, &host, nullptr), CL_SUCCESS);
    return (flags & CL_MEM_USE_HOST_PTR) != 0 && host == at;
  };
  const bool aligned_enough = DeviceAlignedAllocator<float>::kAlignment % d.base_align_bytes == 0;
  const ocl::Buffer view = ctx->view_of(aligned.data(), aligned.size() * sizeof(float));
  EXPECT_EQ(in_place(view, aligned.data()), d.host_unified_memory && aligned_enough);
  const std::vector<float> r = doubled(view, aligned.size());
  for (std::size_t i = 0; i < r.size(); ++i) ASSERT_EQ(r[i], 2.0f * aligned[i]) << i;
  // One float in: 4 bytes off the alignment, so a copy on every device.
  const ocl::Buffer off = ctx->view_of(aligned.data() + 1, expected.size() * sizeof(float));
  EXPECT_FALSE(in_place(off, aligned.data() + 1));
  const std::vector<float> r_off = doubled(off, expected.size());
  for (std::size_t i = 0; i < r_off.size(); ++i) ASSERT_EQ(r_off[i], 2.0f * expected[i]) << i;
}

TEST(OpenCL, EveryShippedKernelBuilds) {
  auto ctx = ocl::Context::create("auto");
  for (const char* file : {"gaussian_density.cl", "regularisation.cl"})
    EXPECT_NO_THROW(ocl::kernel_source(file)) << file;
  EXPECT_NO_THROW(ctx->kernel("gaussian_density.cl", "gaussian_density"));
  EXPECT_NO_THROW(ctx->kernel("regularisation.cl", "regularise_step"));
  EXPECT_THROW(ocl::kernel_source("nonexistent.cl"), ocl::Error);
}

// Every OpenCL object retains its context (OpenCL 1.2 §4.4: the reference count is "for
// identifying memory leaks"), so a pair that left a buffer, kernel or queue behind would raise
// CL_CONTEXT_REFERENCE_COUNT run after run. The sanitized run cannot see such a leak: PoCL's
// allocations are suppressed there (scripts/lsan-suppressions.txt says why).
TEST(OpenCL, ObjectsAreReleased) {
  auto ctx = ocl::Context::create("auto");
  const auto references = [&] {
    cl_uint n = 0;
    EXPECT_EQ(clGetContextInfo(ctx->context(), CL_CONTEXT_REFERENCE_COUNT, sizeof n, &n, nullptr), CL_SUCCESS);
    return n;
  };
  const cl_uint at_start = references();
  PairOptions o;
  o.density.spacing = 1.5f;
  const Structure s = read_structures(test::data("pqr_electrostatics/2LZT-ASH66.pqr")).at(0);
  const Structure t = read_structures(test::data("pqr_electrostatics/2LZT-ASP66.pqr")).at(0);
  const auto run_pair = [&] {
    const MemberProducts ms = prepare_member(s, o, "", ctx.get());
    const MemberProducts mt = prepare_member(t, o, "", ctx.get());
    const PairResult r = compare_pair(ms, mt, o, ctx.get());
    EXPECT_GT(r.global.mapped_area, 0.0);
  };
  run_pair();  // builds and caches the programs: each holds one reference
  const cl_uint after_one = references();
  EXPECT_GT(after_one, at_start) << "the cached programs should hold the context";
  for (int i = 0; i < 2; ++i) run_pair();
  EXPECT_EQ(references(), after_one) << "a pair left OpenCL objects behind";
  {
    auto forked = ctx->fork();  // a second queue, released with its Context
    EXPECT_EQ(references(), after_one + 1);
  }
  EXPECT_EQ(references(), after_one);
}

TEST(OpenCLCommandLine, DevicesListsThePlatform) {
  const auto r = test::run({test::surfdiff_binary(), "devices"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(ocl::list_devices()[0].name), std::string::npos) << r.out;
}

TEST(OpenCLCommandLine, NoPlatformGivesTheInstallHint) {
  const std::string empty = test::scratch_dir("no_icd");
  ::setenv("OCL_ICD_VENDORS", empty.c_str(), 1);
  const auto r = test::run({test::surfdiff_binary(), "devices"});
  ::unsetenv("OCL_ICD_VENDORS");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("pocl-opencl-icd"), std::string::npos) << r.out;
}

TEST(OpenCLCommandLine, ABrokenKernelFileShowsItsBuildLog) {
  const std::string dir = test::scratch_dir("broken_kernels");
  for (const char* f : {"gaussian_density.cl", "regularisation.cl"})
    test::write_file(dir + "/" + f, "__kernel void gaussian_density() { syntax error here }\n");
  ::setenv("SURFDIFF_KERNEL_DIR", dir.c_str(), 1);
  const std::string out = dir + "/out.ply";
  const auto r = test::run({test::surfdiff_binary(), "surface", test::data("zinc_fingers/1znf.pdb"), "-o", out});
  ::unsetenv("SURFDIFF_KERNEL_DIR");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.out.find("build log"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gaussian_density.cl"), std::string::npos) << r.out;
  EXPECT_FALSE(test::file_exists(out));
}

// The program cache (opencl/program_cache.hpp): a fresh process writes one entry per program,
// the next one builds from those entries and gives the same pair bit for bit as a build from
// source (SURFDIFF_KERNEL_CACHE=off), without rewriting them; an entry with a changed byte is
// refused by its checksum, rebuilt from source and written again; result.json reports t_setup.
TEST(OpenCLCommandLine, ProgramCacheIsWrittenReusedAndACorruptEntryRebuilt) {
  namespace fs = std::filesystem;
  const std::string base = test::scratch_dir("program_cache"), cache = base + "/kernels";
  fs::remove_all(cache);
  auto pair = [&](const std::string& out, const std::string& cache_setting) {
    return test::run({"env", "SURFDIFF_KERNEL_CACHE=" + cache_setting, test::surfdiff_binary(), "pair",
                      test::data("zinc_fingers/1znf.pdb"), test::data("zinc_fingers/5znf.pdb"), "--spacing", "1.5",
                      "--potential", "none", "-o", out});
  };
  ASSERT_EQ(pair(base + "/source", "off").exit_code, 0);
  EXPECT_FALSE(fs::exists(cache));
  auto r = pair(base + "/first", cache);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::map<std::string, fs::file_time_type> written;
  for (const auto& f : fs::directory_iterator(cache)) written[f.path().string()] = fs::last_write_time(f);
  EXPECT_EQ(written.size(), 4u) << "one entry per kernel file";
  r = pair(base + "/cached", cache);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("t_setup"), std::string::npos) << r.out;
  for (const auto& [path, time] : written) EXPECT_EQ(fs::last_write_time(path), time) << path << " rewritten";
  for (const char* f : {"mapped.ply"}) {
    EXPECT_EQ(test::read_file(base + "/source/" + f), test::read_file(base + "/first/" + f)) << f;
    EXPECT_EQ(test::read_file(base + "/source/" + f), test::read_file(base + "/cached/" + f)) << f;
  }
  const auto json = nlohmann::json::parse(test::read_file(base + "/cached/result.json"));
  EXPECT_GT(json["times_ms"]["t_setup"].get<double>(), 0.0);

  const std::string victim = written.begin()->first;
  std::string bytes = test::read_file(victim);
  ASSERT_GT(bytes.size(), 100u);
  bytes[bytes.size() / 2] = char(bytes[bytes.size() / 2] ^ 0x5a);
  test::write_file(victim, bytes);
  r = pair(base + "/rebuilt", cache);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(test::read_file(victim), bytes) << "the corrupt entry is written again";
  EXPECT_EQ(test::read_file(base + "/source/mapped.ply"), test::read_file(base + "/rebuilt/mapped.ply"));
}
