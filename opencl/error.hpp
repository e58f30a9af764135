// OpenCL error codes by name, and the exception every OpenCL failure in surfdiff becomes.
#pragma once

#include <stdexcept>
#include <string>

#include <CL/cl.h>

namespace surfdiff::ocl {

// "CL_OUT_OF_RESOURCES" for -5, "CL_UNKNOWN_ERROR(-1234)" for codes OpenCL does not define.
std::string error_name(cl_int code);

class Error : public std::runtime_error {
public:
  Error(const std::string& what, cl_int code)
      : std::runtime_error(what + ": " + error_name(code)), code_(code) {}
  explicit Error(const std::string& what) : std::runtime_error(what), code_(CL_SUCCESS) {}
  cl_int code() const { return code_; }

private:
  cl_int code_;
};

// Throws Error("<what>: CL_...") unless code is CL_SUCCESS.
inline void check(cl_int code, const char* what) {
  if (code != CL_SUCCESS) throw Error(what, code);
}

}  // namespace surfdiff::ocl
