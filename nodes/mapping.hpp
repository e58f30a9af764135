// Mapping deformation (SPEC §7): points walk the two-way GVF onto an isosurface, with path length g.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "nodes/lattice.hpp"     // for ScalarField
#include "nodes/two_way_gvf.hpp" // for GvfField
#include "nodes/vec3.hpp"        // for Vec3
#include "opencl/mapping.hpp"    // for MapGrid, MapSchedule, MapRun

namespace surfdiff {

struct MappingOptions {
  float initial_step = 0.1f;  // first step, × Δ (paper: 0.1·Δ; the original used 1 Å)
  float freeze_step = 0.01f;  // × Δ: a vertex freezes once its step falls below freeze_step·Δ
                              // (the paper's stop bound Δ·10⁻²·σ, applied per vertex)
  int max_iterations = 2000;  // steps at most per vertex
  int check_every = 16;       // steps per OpenCL launch (one host round trip each); once
                              // fewer than 1% of the vertices still move, each launch runs
                              // twice the steps of the one before (results do not depend on it)
  float iso = 0.5f;           // isovalue of the reach density
  // An upper bound of the reach density's values, all ≥ 0 (density_bound(); within float
  // rounding, as ocl::MapGrid::reach_max says), when the caller knows one: the device then
  // skips the gradient at start points the bound shows cannot be frozen. Results do not depend
  // on it; infinity: no bound.
  float reach_max = std::numeric_limits<float>::infinity();
  // Throws InputError naming the option (--map-step, --map-freeze-step, --map-iterations, --iso;
  // check_every, which has none, as MappingOptions::check_every) for a value out of range.
  void validate() const;
};

// The largest of `values` when all are ≥ 0 and finite (a density's), else infinity: a bound for
// MappingOptions::reach_max.
float density_bound(const std::vector<float>& values);

// How a vertex's walk ended.
enum class PathEnd : std::uint8_t {
  running = 0,       // still moving at max_iterations (not converged)
  converged = 1,     // frozen: its step fell below the freeze bound after a crossing
  stalled = 2,       // zero-length field vector (far from both surfaces, or cancelling forces)
  trapped = 3,       // its move turned by more than 90° without a crossing: a sink of sign·v
                     // away from the isosurface (a cavity, a GVF saddle); it stops there
  left_lattice = 4,  // stepped out of the lattice, where the field is not defined
};

struct VertexPaths {
  std::vector<Vec3> position;           // end positions, Å
  // Net path length, Å: the sum of step lengths, a step taken after an odd number of
  // crossings counted negative (SPEC §7). ≈ the distance travelled to the isosurface, ≥ 0.
  std::vector<float> g;
  std::vector<std::uint8_t> converged;  // 1 when frozen before max_iterations (end = converged)
  std::vector<PathEnd> end;             // how each walk ended
  std::vector<int> steps;               // steps taken per vertex
  std::vector<int> crossings;           // isosurface crossings per vertex
  int iterations = 0;                   // steps taken by the slowest vertex (≤ max_iterations)
  std::size_t unconverged = 0;          // vertices with converged = 0, of which:
  std::size_t stalled = 0, trapped = 0, left_lattice = 0;  // (the rest ran out of iterations)
};

// Moves every start point along sign·normalize(v(x)) (v trilinear from the GVF), with
// sign = −1 where the `reach` density is above iso (inside) and +1 outside; when the point
// crosses reach's isosurface the sign flips and its step halves; it freezes when its step falls
// below freeze_step·Δ. A point already on the isosurface (first-order distance
// |ρ−iso|/|∇ρ| below the freeze bound) is frozen from the start. g accumulates each step's
// length, negative after an odd number of crossings (net length). A zero-length v stops the
// point where it is (no NaN); so do a turn of more than 90° between two moves with no
// crossing between them (a sink of the field: the point would oscillate there until
// max_iterations) and a step out of the lattice; all three count as not converged.
// Used for mapping (reach = V_T) and for backtracking refined vertices toward S (reach = V_S).
// field and reach_density must share one lattice and start points be finite, or
// std::invalid_argument (a caller's mistake, not bad input). ctx == nullptr runs the serial reference.
VertexPaths deform_onto(const std::vector<Vec3>& start, const GvfField& field,
                        const ScalarField& reach_density, const MappingOptions& options,
                        const ocl::Context* ctx);

// deform_onto on a device in parts, for a caller that does not wait for the device (graph/'s
// map and refine stages drive an ocl::MapWalk from event callbacks). deform_onto(ctx) is
// device_walk → ocl::deform_on_device on its walkway → paths_from_run, so both give the same
// paths bit for bit.
struct DeviceWalk {
  ocl::MapGrid grid;
  ocl::MapSchedule schedule;
  std::vector<float> xyz;  // 3 floats per start point, Å
};
// The walk's inputs as the kernels take them; checks as deform_onto does.
DeviceWalk device_walk(const std::vector<Vec3>& start, const GvfField& field, const ScalarField& reach_density,
                       const MappingOptions& options);
// A new walkway buffer (v and ρ_reach per node) on ctx, made without a blocking call: packed by
// a kernel from field.device when the field is on ctx's context, else packed here and copied.
// (The walkways a GVF leaves on the device, GvfField::walkway_source and walkway_target, need no
// packing: deform_onto walks on them when its reach is S's or T's density, and so does graph/.)
ocl::Buffer device_walkway(const ocl::Context& ctx, const GvfField& field, const ScalarField& reach_density);
// The paths from the kernels' end state (start: the walk's start points).
VertexPaths paths_from_run(const std::vector<Vec3>& start, const ocl::MapRun& run);

}  // namespace surfdiff
