// Shared by the libFuzzer targets: the input as a file with a given extension, and the oracle.
#pragma once

#include <unistd.h>  // for getpid

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "nodes/error.hpp"  // for InputError

namespace surfdiff::fuzz {

// Writes the fuzz input to one file per process (in $SURFDIFF_FUZZ_TMP, else /dev/shm or
// /tmp) named "input<extension>", so that readers that take a path see it, extension included.
inline std::string input_file(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  static const std::string dir = [] {
    const char* env = std::getenv("SURFDIFF_FUZZ_TMP");
    std::string base = env && *env ? env : (std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : "/tmp");
    std::string d = base + "/surfdiff-fuzz-" + std::to_string(getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = dir + "/input" + extension;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// The contract every reader keeps for bad input: it throws InputError with a non-empty
// `where` and a one-line message. Anything else (another exception type, a multi-line
// message) is a finding: abort so that libFuzzer keeps the input.
template <class Body>
void expect_clean(Body&& body) {
  try {
    body();
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (e.where().empty() || what.find('\n') != std::string::npos) {
      std::fprintf(stderr, "fuzz: InputError breaks the one-line contract: [%s]\n", what.c_str());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: escaped exception that is not an InputError: %s\n", e.what());
    std::abort();
  }
}

}  // namespace surfdiff::fuzz
