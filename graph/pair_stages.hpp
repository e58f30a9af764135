// The pair chain's stages (SPEC.md §2, §6–§10), each a function of the members' products and
// of the products of the stages before it. compare_pair runs them in order; the ensemble graph
// runs each as its own flow-graph node (graph/stage_nodes.hpp). Every product is immutable
// once made, so stages share them through shared_ptr<const ...>.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "graph/pair_chain.hpp"

namespace surfdiff {

// Where a stage runs: on the host's cores, or enqueuing kernels on an OpenCL device.
enum class StagePlace { Host, Device };

// The mapping options of a pair (its isovalue set from the density's).
MappingOptions mapping_options(const PairOptions& o);
// The same for a walk whose reach density's values are at most reach_max.
MappingOptions mapping_options(const PairOptions& o, float reach_max);

// align: S's rigid transform onto T (identity without alignment).
struct PairAlignment {
  Alignment alignment;
  double t_align = 0;  // ms (Table 1 counts it in t_mesh)
};
PairAlignment align_stage(const MemberProducts& S, const MemberProducts& T, const PairOptions& o);

// pair lattice: the common lattice in T's frame, both densities and their active cells on it.
struct PairGeometry {
  Lattice lattice;
  ScalarField density_S, density_T;
  std::vector<std::uint8_t> active_S, active_T;
  // Bounds of density_S's and density_T's values: their members' density_max (the walks'
  // MappingOptions::reach_max).
  float max_S = std::numeric_limits<float>::infinity(), max_T = std::numeric_limits<float>::infinity();
  double t_lattice = 0;  // ms (t_vol)
};
PairGeometry lattice_stage(const MemberProducts& S, const MemberProducts& T, const PairAlignment& a,
                           const PairOptions& o);

// two-way GVF on the pair lattice (device when ctx is set).
struct PairField {
  GvfField gvf;
  double t_gvf = 0;  // ms
};
PairField gvf_stage(const PairGeometry& g, const PairOptions& o, const ocl::Context* ctx);

// The vertices of S on their way onto T: after the mapping deformation, then after each
// refinement level (new midpoints transported onto T and backtracked onto S).
struct PairMapping {
  Mesh mapped;                      // positions on T (target frame), triangles
  std::vector<Vec3> source_in_T;    // each vertex's position on S, moved into T's frame
  std::vector<float> g;
  std::vector<std::uint8_t> converged;
  std::size_t source_vertices = 0;
  int map_iterations = 0;
  std::size_t map_unconverged = 0;
  int refinement_levels = 0;
  std::size_t refined_vertices = 0, backtrack_unconverged = 0;
  double t_map = 0, t_sub = 0, t_back = 0;  // ms
};
PairMapping map_stage(const MemberProducts& S, const PairAlignment& a, const PairGeometry& g,
                      const PairField& f, const PairOptions& o, const ocl::Context* ctx);
// One refinement level in three parts: split (host) → the midpoints' walk onto T, then their
// walk back onto S (device) → append (host). refine_stage runs them in turn; the stage graph
// runs the walks asynchronously between the two host parts.
struct RefineLevel {
  std::vector<Triangle> triangles;  // the mesh after the split
  std::vector<Vec3> midpoints;                          // of the long edges, on T
};
// The next level's split of m (its time added to m.t_sub), or nothing when m is final: the
// last level is done, or no edge is longer than the bound.
std::optional<RefineLevel> refine_split(PairMapping& m, const PairGeometry& g, const PairOptions& o);
// The level's new vertices into m: positions onto T, their ends on S, g and convergence.
void refine_append(PairMapping& m, RefineLevel level, const VertexPaths& onto_T, const VertexPaths& back_to_S);

// map_stage in two parts, for a caller that runs the walk itself: S's vertices moved into T's
// frame (the walk's start points), then the walk's paths into the mapping.
PairMapping map_start(const MemberProducts& S, const PairAlignment& a);
void map_finish(PairMapping& m, VertexPaths paths);

// Refinement and transport, then backtracking, every level (starts from a copy of m).
PairMapping refine_stage(const PairMapping& m, const PairGeometry& g, const PairField& f,
                         const PairOptions& o, const ocl::Context* ctx);

// Unmapped triangles, the attributes at both ends of every path, the descriptors.
PairResult measure_stage(const MemberProducts& S, const MemberProducts& T, const PairAlignment& a,
                         const PairGeometry& g, const PairField& f, const PairMapping& m,
                         const PairOptions& o, bool include_member_times);

}  // namespace surfdiff
