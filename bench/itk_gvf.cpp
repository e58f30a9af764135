// ITK's GradientVectorFlowImageFilter on a given F~ field, timed: the comparison the issue asks for.
// Usage: surfdiff_bench_itk INPUT.raw ITERATIONS [THREADS]   (INPUT: int32 nx ny nz, then 3 floats
// per node, x fastest). Prints one JSON object with the seconds the filter's Update() took.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#include <itkCovariantVector.h>
#include <itkGradientVectorFlowImageFilter.h>
#include <itkImage.h>
#include <itkMultiThreaderBase.h>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s INPUT.raw ITERATIONS [THREADS]\n", argv[0]);
    return 2;
  }
  const int iterations = std::atoi(argv[2]);
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  std::ifstream f(argv[1], std::ios::binary);
  std::int32_t dims[3] = {0, 0, 0};
  f.read(reinterpret_cast<char*>(dims), sizeof(dims));
  const std::size_t nodes = std::size_t(dims[0]) * dims[1] * dims[2];
  std::vector<float> v(3 * nodes);
  f.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size() * sizeof(float)));
  if (!f || nodes == 0) {
    std::fprintf(stderr, "%s: cannot read the field\n", argv[1]);
    return 1;
  }

  using Vector = itk::CovariantVector<float, 3>;
  using Image = itk::Image<Vector, 3>;
  itk::MultiThreaderBase::SetGlobalDefaultNumberOfThreads(threads);
  Image::Pointer image = Image::New();
  Image::SizeType size;
  for (int a = 0; a < 3; ++a) size[a] = itk::SizeValueType(dims[a]);
  Image::RegionType region;
  region.SetSize(size);
  image->SetRegions(region);
  image->Allocate();
  Vector* buffer = image->GetBufferPointer();  // x fastest, as ours
  for (std::size_t n = 0; n < nodes; ++n)
    for (int c = 0; c < 3; ++c) buffer[n][c] = v[3 * n + std::size_t(c)];

  using Filter = itk::GradientVectorFlowImageFilter<Image, Image, float>;
  Filter::Pointer gvf = Filter::New();
  gvf->SetInput(image);
  gvf->SetIterationNum(iterations);
  const auto t0 = std::chrono::steady_clock::now();
  gvf->Update();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"seconds\": %.6f, \"iterations\": %d, \"threads\": %d, \"time_step\": %g, "
              "\"noise_level\": %g, \"lattice\": [%d, %d, %d]}\n",
              s, iterations, threads, gvf->GetTimeStep(), gvf->GetNoiseLevel(), dims[0], dims[1], dims[2]);
  return 0;
}
