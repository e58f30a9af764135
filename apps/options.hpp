// Command-line options shared by several subcommands (structure selection, surface, device).
#pragma once

#include <memory>
#include <exception>
#include <string>
#include <vector>

#include "graph/ensemble.hpp"
#include "graph/pair_chain.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/regularisation.hpp"
#include "nodes/structure.hpp"

namespace CLI {
class App;
}
namespace surfdiff::ocl {
class Context;
}

namespace surfdiff::app {

struct SurfaceOptions {
  StructureOptions structure;
  DensityOptions density;
  RegularisationOptions regularisation;
  std::string device = "auto";
};

// Adds --spacing --iso --radius-scale --cutoff --padding --max-voxels --regularize --hydrogens
// --keep-waters --no-hetero --chains --device to cmd, bound to o.
void add_surface_options(CLI::App& cmd, SurfaceOptions& o);

// Everything a pair comparison takes from the command line (pair and ensemble).
struct PairCommandOptions {
  SurfaceOptions surface;
  PairOptions pair;
  std::string potential = "auto", align_atoms = "backbone";
  // The PairOptions these flags describe, validated (InputError naming the option).
  PairOptions resolve() const;
};
void add_pair_options(CLI::App& cmd, PairCommandOptions& o);

// What an ensemble run takes from the command line (surfdiff ensemble and surfdiff-mpi).
struct EnsembleCommandOptions {
  std::vector<std::string> inputs;
  std::string output, pairs = "all", topology, frames = "::";
  int threads = 0;
  std::size_t max_in_flight = 0, member_cache = 0;
  double memory_mb = 2048;
  bool resume = false, save_pairs = false, quiet = false;
  PairCommandOptions options;
  // Reads the members and fills o (pair options, pair selection, threads, budget, resume);
  // InputError naming the option for values out of range.
  std::vector<Structure> resolve(EnsembleOptions& o) const;
  // The same for members the caller already holds (the Python module's arrays): fills o from
  // these flags; InputError naming the option.
  void configure(const std::vector<Structure>& members, EnsembleOptions& o) const;
};
// Adds the inputs, -o and the ensemble flags; per_rank words the help for surfdiff-mpi.
void add_ensemble_options(CLI::App& cmd, EnsembleCommandOptions& o, bool per_rank = false);

// Creates the folder an output file (-o) goes into; InputError("-o", ...) when it cannot.
void create_parent_directory(const std::string& path);

// The OpenCL context for --device, created once per process.
std::shared_ptr<ocl::Context> opencl_context(const std::string& device);
// --device for the ensemble: "all", a list "0,2" (each device its own context) or one device.
std::vector<std::shared_ptr<ocl::Context>> opencl_contexts(const std::string& device);

// Milliseconds since `start` (steady clock).
double ms_since(double start);
double now_ms();

// CLI11 (2.3) converts a flag's value ("--no-align=N") with std::stoll and lets std::out_of_range
// escape CLI::App::parse for a number beyond 64 bits. The one-line message for that case, naming
// the argument: "--no-align: the value '588...' is out of range"; without such an argument,
// "the command line: <what>".
std::string out_of_range_message(const std::vector<std::string>& args, const std::exception& e);

}  // namespace surfdiff::app
