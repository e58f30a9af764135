// OpenCL launcher of the mapping deformation (kernels/mapping.cl): vertices walk the GVF.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "opencl/context.hpp"  // for Context, Buffer

namespace surfdiff::ocl {

// The lattice both the field and the reach density live on.
struct MapGrid {
  float ox = 0, oy = 0, oz = 0;  // origin, Å
  float spacing = 1.0f;          // Δ, Å
  int nx = 0, ny = 0, nz = 0;
  // The largest ρ of the reach density (whose values are ≥ 0), or a value no ρ exceeds by more
  // than float rounding (1e-5 relative): bounds |∇ρ| by √3·reach_max/Δ, so that map_init skips
  // the gradient of a vertex that bound shows is not frozen at the start. Infinity (no bound)
  // leaves every vertex to the gradient.
  float reach_max = std::numeric_limits<float>::infinity();
  std::size_t nodes() const { return std::size_t(nx) * ny * nz; }
};

struct MapSchedule {
  float initial_step = 0.1f;   // Å
  float freeze_bound = 0.01f;  // Å: a vertex freezes once its step falls below it
  int max_iterations = 2000;
  int check_every = 16;        // steps per launch; the frozen counter is read after each.
                               // Once fewer than 1% of the vertices still move, each launch
                               // runs twice as many steps as the one before (few launches
                               // for the stragglers).
  float iso = 0.5f;
  // Vertices per work-item of the step kernel: 1 (map_steps, what a GPU gets) or 2
  // (map_steps_x2, what a CPU gets: two walks to overlap per core); 0 picks by the device.
  int vertices_per_item = 0;
};

// Per-vertex end state, as the kernels keep it.
struct MapRun {
  std::vector<float> pos_g;   // 4 per vertex: x, y, z (Å), g (net path length, Å)
  // 0 still moving at max_iterations, 1 frozen (converged), 2 stalled (zero field), 3 trapped
  // (turned back without crossing), 4 left the lattice; see kernels/mapping.cl.
  std::vector<int> status;
  std::vector<int> steps;     // steps taken
  std::vector<int> crossings; // isosurface crossings
  int launches = 0;           // step launches (each one host round trip)
};

// The lattice buffer the walk samples: one float4 (vx, vy, vz, ρ_reach) per node, built on
// the device from a GVF field buffer (float4 vx, vy, vz, b) and a reach density (float).
Buffer walkway(const Context& ctx, const MapGrid& grid, const Buffer& field, const Buffer& reach);

// The same, without a blocking call: the reach density is copied into its buffer when the
// buffer is made, and the pack kernel is enqueued, not waited for.
Buffer walkway_enqueued(const Context& ctx, const MapGrid& grid, const Buffer& field, const std::vector<float>& reach);
// A walkway packed on the host (pack_walkway's layout), copied into a new buffer.
Buffer walkway_copied(const Context& ctx, const std::vector<float>& packed);

// The walk of deform_on_device, one launch at a time, for callers that do not wait: start()
// and each advance() enqueue their commands, flush, and return the event to wait for (by an
// event callback, say) before the next advance(); advance() returns nullptr once the end state
// is on the host, and take() then gives it. The commands and the launches' step counts are
// deform_on_device's, so the results are the same bit for bit. ctx, walkway and this object
// must outlive the last event; one thread at a time may call it.
class MapWalk {
public:
  MapWalk(const Context& ctx, const MapGrid& grid, const Buffer& walkway, const std::vector<float>& start,
          const MapSchedule& schedule);
  ~MapWalk();
  MapWalk(const MapWalk&) = delete;
  MapWalk& operator=(const MapWalk&) = delete;
  cl_event start();
  cl_event advance();
  MapRun take();

private:
  cl_event read_frozen();
  cl_event read_end_state();
  void hold(cl_event e);

  const Context& ctx_;
  MapGrid grid_;
  const Buffer& walkway_;
  MapSchedule schedule_;
  std::size_t n_ = 0;
  MapRun run_;
  std::vector<cl_int> state_host_;
  Buffer pos_, walk_, last_, state_, frozen_;
  Kernel steps_;
  std::size_t per_item_ = 1;  // vertices per work-item of steps_
  cl_uint done_vertices_ = 0;
  int taken_ = 0, chunk_ = 0;
  enum class Phase { Idle, Walking, Reading, Done } phase_ = Phase::Idle;
  cl_event event_ = nullptr;
};

// Walks every start point (3 floats a vertex, Å) on a walkway buffer.
MapRun deform_on_device(const Context& ctx, const MapGrid& grid, const Buffer& walkway,
                        const std::vector<float>& start, const MapSchedule& schedule);

}  // namespace surfdiff::ocl
