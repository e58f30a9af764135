// The OpenCL sources compiled into the binary (generated from opencl/kernels/*.cl).
#pragma once

#include <vector>

namespace surfdiff::ocl {

struct EmbeddedKernel {
  const char* file;    // base name, e.g. "regularisation.cl"
  const char* source;  // the file's text
};

const std::vector<EmbeddedKernel>& embedded_kernels();

}  // namespace surfdiff::ocl
