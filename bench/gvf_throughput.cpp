#include "bench/gvf_throughput.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <thread>
#include <vector>

#include "bench/bench_support.hpp"
#include "graph/pair_chain.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/pair_lattice.hpp"
#include "opencl/context.hpp"
#include "opencl/gvf.hpp"

namespace surfdiff::bench {

namespace {

// STREAM's triad a = b + s·c over float arrays far larger than the caches, on every core;
// 12 bytes per element (STREAM's convention: no write-allocate traffic counted).
double triad_gb_per_s(int repeats) {
  const std::size_t n = std::size_t(1) << 24;  // 64 MB per array
  std::vector<float> a(n, 0.0f), b(n, 1.0f), c(n, 2.0f);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  double best = 1e30;
  for (int r = 0; r < repeats + 1; ++r) {
    const float s = 0.5f + float(r);
    const double t0 = now_ms();
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        const std::size_t lo = n * t / threads, hi = n * (t + 1) / threads;
        for (std::size_t i = lo; i < hi; ++i) a[i] = b[i] + s * c[i];
      });
    for (auto& th : pool) th.join();
    const double dt = now_ms() - t0;
    if (r > 0) best = std::min(best, dt);  // the first run touches the pages
  }
  volatile float sink = a[n / 2];
  (void)sink;
  return 12.0 * double(n) / (best * 1e-3) / 1e9;
}

// Eq. 5 over three float arrays and a fixed-node mask, one thread: the serial baseline the
// issue names, written the way a careful C++ programmer would (rows hoisted, the interior of a
// row branch-free so that the compiler vectorises it with the project's flags), not a straw man.
// Neumann boundary: a neighbour outside the lattice is the node itself. Same expressions, same
// order as the kernel, so the results agree bit for bit.
void plain_gvf(std::vector<float> v[3], const std::vector<std::uint8_t>& fixed, int nx, int ny,
               int nz, float dt, int iterations) {
  std::vector<float> next[3] = {v[0], v[1], v[2]};
  const std::size_t sy = std::size_t(nx), sz = std::size_t(nx) * ny;
  for (int it = 0; it < iterations; ++it) {
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j) {
          const std::size_t row = std::size_t(j) * sy + std::size_t(k) * sz;
          const float* f = v[c].data() + row;
          const float* ym = v[c].data() + (j > 0 ? row - sy : row);
          const float* yp = v[c].data() + (j < ny - 1 ? row + sy : row);
          const float* zm = v[c].data() + (k > 0 ? row - sz : row);
          const float* zp = v[c].data() + (k < nz - 1 ? row + sz : row);
          const std::uint8_t* fx = fixed.data() + row;
          float* out = next[c].data() + row;
          auto node = [&](int i, float xm, float xp) {
            const float lap = xm + xp + ym[i] + yp[i] + zm[i] + zp[i] - 6.0f * f[i];
            return f[i] + (fx[i] ? 0.0f : dt) * lap;
          };
          if (nx == 1) {
            out[0] = node(0, f[0], f[0]);
            continue;
          }
          out[0] = node(0, f[0], f[1]);
          for (int i = 1; i < nx - 1; ++i) {
            const float lap = f[i - 1] + f[i + 1] + ym[i] + yp[i] + zm[i] + zp[i] - 6.0f * f[i];
            out[i] = f[i] + (fx[i] ? 0.0f : dt) * lap;
          }
          out[nx - 1] = node(nx - 1, f[nx - 2], f[nx - 1]);
        }
    }
    for (int c = 0; c < 3; ++c) v[c].swap(next[c]);
  }
}

struct PairVolumes {
  Lattice lattice;
  ScalarField ds, dt;
  std::vector<std::uint8_t> as, at;
};

// The CALB pair lattice with both densities and their active cells, as compare_pair makes them.
PairVolumes calb_pair_volumes(float spacing, const ocl::Context& ctx) {
  const PairOptions o = benchmark_options(spacing);
  const std::string d = data_dir();
  const Structure S = read_member(d + "/calb/1tca_md_frame2050.pdb");
  const Structure T = read_member(d + "/calb/1tca.pdb");
  const MemberProducts ms = prepare_member(S, o, "", &ctx), mt = prepare_member(T, o, "", &ctx);
  const Alignment a = align(S, T, o.alignment);
  PairVolumes p;
  p.lattice = pair_lattice(mt.density.field.lattice, ms.atoms, a.source_to_target, o.density);
  p.dt = embed(mt.density.field, p.lattice);
  p.ds = resample(ms.density.field, a.source_to_target, p.lattice);
  p.at = active_cells(p.dt, o.density.iso);
  p.as = active_cells(p.ds, o.density.iso);
  return p;
}

}  // namespace

nlohmann::json run_gvf_throughput(const GvfThroughputOptions& o, const ocl::Context& ctx) {
  const PairVolumes pv = calb_pair_volumes(o.spacing, ctx);
  const Lattice& l = pv.lattice;
  const std::size_t nodes = l.voxels();
  const ocl::GvfGrid grid{l.nx, l.ny, l.nz, l.spacing};
  const ocl::GvfInput in{pv.ds.values.data(), pv.as.data(), pv.dt.values.data(), pv.at.data()};
  const float dt = 1.0f / 6.0f;

  // Device: the iterations alone, timed by the launcher from the first step's launch (the
  // border forces complete) to the last step's completion; median over repetitions.
  std::vector<double> t_iterations;
  for (int r = 0; r < 2 * o.repeats + 1; ++r) {
    ocl::Buffer field;
    const ocl::GvfRun run = ocl::gvf_on_device(ctx, grid, in, {o.iterations, dt, 0.0f, 10}, field);
    ctx.finish();
    if (r > 0) t_iterations.push_back(run.iterations_ms);  // the first run builds the kernels
  }
  const double dev_ms = std::max(1e-3, Stats::of(t_iterations).median);
  const double vox_it = double(nodes) * o.iterations;
  const double dev_rate = vox_it / (dev_ms * 1e-3);
  // Per node and iteration: three floats read, three written, one flag byte read (STREAM's
  // convention: neighbours re-read from cache and write-allocate traffic are not counted).
  const double dev_gbs = 25.0 * vox_it / (dev_ms * 1e-3) / 1e9;

  // The device result, for checking the plain loop against it.
  std::vector<float> init, device_v;
  ocl::gvf(ctx, grid, in, {0, dt, 0.0f, 10}, init);
  ocl::gvf(ctx, grid, in, {o.iterations, dt, 0.0f, 10}, device_v);

  // Plain single-thread loop over three float arrays.
  std::vector<std::uint8_t> fixed(nodes);
  std::vector<float> start[3];
  for (int c = 0; c < 3; ++c) start[c].resize(nodes);
  for (std::size_t n = 0; n < nodes; ++n) {
    for (int c = 0; c < 3; ++c) start[c][n] = init[4 * n + std::size_t(c)];
    fixed[n] = init[4 * n + 3] == 1.0f;
  }
  std::vector<double> t_plain;
  float plain_diff = 0;
  for (int r = 0; r < std::max(3, o.repeats / 2); ++r) {
    std::vector<float> v[3] = {start[0], start[1], start[2]};
    const double t0 = now_ms();
    plain_gvf(v, fixed, l.nx, l.ny, l.nz, dt, o.iterations);
    t_plain.push_back(now_ms() - t0);
    if (r == 0)
      for (std::size_t n = 0; n < nodes; ++n)
        for (int c = 0; c < 3; ++c)
          plain_diff = std::max(plain_diff, std::fabs(v[c][n] - device_v[4 * n + std::size_t(c)]));
  }
  const double plain_ms = Stats::of(t_plain).median;
  const double plain_rate = vox_it / (plain_ms * 1e-3);

  const double triad = triad_gb_per_s(o.repeats);

  nlohmann::json itk = nullptr;
  double itk_rate = 0;
  if (!o.itk_binary.empty()) {
    const std::string input = o.scratch + "/gvf_input.raw", output = o.scratch + "/itk.json";
    {
      std::ofstream f(input, std::ios::binary);
      const std::int32_t dims[3] = {l.nx, l.ny, l.nz};
      f.write(reinterpret_cast<const char*>(dims), sizeof(dims));
      for (std::size_t n = 0; n < nodes; ++n) f.write(reinterpret_cast<const char*>(&init[4 * n]), 12);
    }
    const std::string cmd = o.itk_binary + " " + input + " " + std::to_string(o.iterations) + " > " + output;
    if (std::system(cmd.c_str()) == 0) {
      std::ifstream f(output);
      itk = nlohmann::json::parse(f, nullptr, false);
      if (!itk.is_discarded() && itk.contains("seconds"))
        itk_rate = vox_it / itk["seconds"].get<double>();
    }
  }

  nlohmann::json j = {
      {"lattice", {l.nx, l.ny, l.nz}},
      {"iterations", o.iterations},
      {"device", ctx.device().name},
      {"triad_gb_per_s", triad},
      {"device_ms", dev_ms},
      {"device_voxel_iterations_per_s", dev_rate},
      {"device_gb_per_s", dev_gbs},
      {"device_fraction_of_triad", dev_gbs / triad},
      {"plain_ms", plain_ms},
      {"plain_voxel_iterations_per_s", plain_rate},
      {"plain_max_abs_difference_to_device", plain_diff},
      {"device_over_plain", dev_rate / plain_rate},
      {"itk", itk},
  };
  if (itk_rate > 0) {
    j["itk_voxel_iterations_per_s"] = itk_rate;
    j["device_over_itk"] = dev_rate / itk_rate;
  }
  std::printf("\nGVF iterations on the CALB pair lattice %dx%dx%d, %d iterations (device %s)\n", l.nx,
              l.ny, l.nz, o.iterations, ctx.device().name.c_str());
  std::printf("  triad (STREAM-like, %u threads):   %.1f GB/s\n", std::max(1u, std::thread::hardware_concurrency()), triad);
  std::printf("  device GVF:  %.2f ms  %.2f G voxel-it/s  %.1f GB/s (%.0f %% of triad)\n", dev_ms,
              dev_rate / 1e9, dev_gbs, 100 * dev_gbs / triad);
  std::printf("  plain 1-thread loop (3 arrays): %.2f ms  %.2f G voxel-it/s  (max |diff| to device %.2g)\n",
              plain_ms, plain_rate / 1e9, plain_diff);
  std::printf("  device / plain: %.2fx\n", dev_rate / plain_rate);
  if (itk_rate > 0)
    std::printf("  ITK GradientVectorFlowImageFilter: %.3f s  %.2f M voxel-it/s; device / ITK: %.0fx\n",
                itk["seconds"].get<double>(), itk_rate / 1e6, dev_rate / itk_rate);
  else
    std::printf("  ITK: not run\n");
  return j;
}

}  // namespace surfdiff::bench
