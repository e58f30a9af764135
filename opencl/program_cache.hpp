// A disk cache of built OpenCL programs, so that a fresh process does not build its kernels
// again. PoCL keeps its own cache, but finding an entry there means running clang's
// preprocessor over the source (about a sixth of a one-off `surfdiff pair`'s CPU time on the
// CPU device); a program made from its binary skips that. An entry is the device's binary
// (CL_PROGRAM_BINARIES) with an FNV-1a checksum behind it, named by a hash of the platform,
// device, driver, build options and source; it is written to a temporary name and renamed, so
// concurrent processes never read half an entry. One that does not match its checksum, or that
// the driver refuses, is rebuilt from source and written again.
#pragma once

#include <string>

#include <CL/cl.h>

namespace surfdiff::ocl {

// Where entries live: $SURFDIFF_KERNEL_CACHE, else $XDG_CACHE_HOME/surfdiff/kernels, else
// $HOME/.cache/surfdiff/kernels; "" (caching off) when SURFDIFF_KERNEL_CACHE is "0" or "off",
// or no directory can be named.
std::string program_cache_dir();

// The entry's file for this program ("" when caching is off).
std::string program_cache_path(cl_device_id device, const std::string& options, const std::string& source);

// The program made and built from the entry at path, or nullptr when there is none or it is
// not usable (the caller then builds from source).
cl_program load_cached_program(cl_context context, cl_device_id device, const std::string& path,
                               const std::string& options);

// Writes prog's binary to path (best effort: a cache that cannot be written is only slower).
void store_cached_program(cl_program prog, const std::string& path);

}  // namespace surfdiff::ocl
