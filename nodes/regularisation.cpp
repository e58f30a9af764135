#include "nodes/regularisation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "nodes/error.hpp"
#include "opencl/regularisation.hpp"

namespace surfdiff {

// × Δ: the final Newton projection of a vertex ends after a step shorter than this (1e-4 Å at
// Δ = 1; float positions of a protein-sized box resolve ≈1e-5 Å).
constexpr float kProjectionStop = 1e-4f;

void RegularisationOptions::validate() const {
  if (iterations < 0) throw InputError("--regularize", "must be ≥ 0 iterations");
  if (!(external_weight >= 0 && external_weight <= 1))
    throw InputError("--regularize", "external weight μ must lie in [0, 1]");
  if (projection_steps < 0) throw InputError("--regularize", "projection steps must be ≥ 0");
  if (!(tension >= 0 && rigidity >= 0 && force_scale > 0 && initial_step > 0 &&
        freeze_displacement > 0))
    throw InputError("--regularize", "τ, ρ must be ≥ 0 and σ, steps > 0");
}

void vertex_adjacency(const Mesh& mesh, std::vector<int>& start, std::vector<int>& neighbours) {
  // Two flat passes (count, fill) and a sort per vertex: no per-vertex allocations.
  const std::size_t n = mesh.positions.size();
  std::vector<int> offset(n + 1, 0);
  for (const Triangle& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) offset[std::size_t(t[e]) + 1] += 2;
  for (std::size_t v = 0; v < n; ++v) offset[v + 1] += offset[v];
  std::vector<int> all(static_cast<std::size_t>(offset[n]));
  std::vector<int> fill(offset.begin(), offset.end() - 1);
  for (const Triangle& t : mesh.triangles)
    for (int e = 0; e < 3; ++e) {
      int& at = fill[t[e]];
      all[std::size_t(at++)] = int(t[(e + 1) % 3]);
      all[std::size_t(at++)] = int(t[(e + 2) % 3]);
    }
  start.assign(n + 1, 0);
  neighbours.clear();
  neighbours.reserve(all.size() / 2 + n);
  for (std::size_t v = 0; v < n; ++v) {
    int* first = all.data() + offset[v];
    int* last = all.data() + offset[v + 1];
    std::sort(first, last);
    last = std::unique(first, last);
    neighbours.insert(neighbours.end(), first, last);
    start[v + 1] = int(neighbours.size());
  }
}

namespace {

// |phi - iso| / |grad phi| from one sample s = (phi, grad phi): the first-order distance to
// the level set.
float first_order_distance(const float s[4], float iso) {
  const float g = std::sqrt(s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
  return g > 1e-12f ? std::fabs(s[0] - iso) / g : 0.0f;
}

float first_order_distance(const float* packed, const Lattice& l, const Vec3& p,
                           float iso) {
  float s[4];
  sample_packed(packed, l, p, s);
  return first_order_distance(s, iso);
}

// The serial reference, step for step the arithmetic of kernels/regularisation.cl.
int regularise_serial(std::vector<Vec3>& pos, const std::vector<int>& start,
                      const std::vector<int>& nb, const float* packed,
                      const Lattice& l, const RegularisationOptions& o, std::size_t& frozen_count) {
  const std::size_t n = pos.size();
  std::vector<Vec3> lap(n), next(n);
  std::vector<float> step(n, o.initial_step * l.spacing);
  std::vector<int> side(n, 0), frozen(n, 0);
  const float freeze_len = o.freeze_displacement * l.spacing;
  int it = 0;
  for (; it < o.iterations; ++it) {
    for (std::size_t v = 0; v < n; ++v) {
      Vec3 sum;
      for (int a = start[v]; a < start[v + 1]; ++a) sum += pos[std::size_t(nb[std::size_t(a)])];
      const int count = start[v + 1] - start[v];
      lap[v] = count > 0 ? sum / float(count) - pos[v] : Vec3{};
    }
    for (std::size_t v = 0; v < n; ++v) {
      if (frozen[v]) { next[v] = pos[v]; continue; }
      Vec3 sum;
      for (int a = start[v]; a < start[v + 1]; ++a) sum += lap[std::size_t(nb[std::size_t(a)])];
      const int count = start[v + 1] - start[v];
      const Vec3 lap2 = count > 0 ? sum / float(count) - lap[v] : Vec3{};
      Vec3 f_int = lap[v] * o.tension - lap2 * o.rigidity;
      float s[4];
      sample_packed(packed, l, pos[v], s);
      const float glen = std::sqrt(s[1] * s[1] + s[2] * s[2] + s[3] * s[3]);
      Vec3 f_ext;
      if (glen > 1e-12f) {
        const Vec3 outward = Vec3(-s[1], -s[2], -s[3]) / glen;
        f_int -= outward * dot(f_int, outward);
        const float d = (s[0] - o.iso) / glen;
        const int sgn = d > 0.0f ? 1 : -1;
        if (side[v] != 0 && side[v] != sgn) step[v] *= 0.5f;
        side[v] = sgn;
        f_ext = outward * (float(sgn) * std::fmin(step[v], std::fabs(d)));
      }
      const Vec3 disp = (f_int * (1.0f - o.external_weight) + f_ext * o.external_weight) * o.force_scale;
      next[v] = pos[v] + disp;
      if (norm(disp) < freeze_len) frozen[v] = 1;
    }
    std::swap(pos, next);
    if ((it + 1) % 5 == 0 &&
        std::count(frozen.begin(), frozen.end(), 1) == std::ptrdiff_t(n)) {
      ++it;
      break;
    }
  }
  frozen_count = std::size_t(std::count(frozen.begin(), frozen.end(), 1));
  if (o.iterations > 0) {
    const float max_move = 0.25f * l.spacing, stop_move = kProjectionStop * l.spacing;
    for (Vec3& p : pos)
      for (int s = 0; s < o.projection_steps; ++s) {
        float f[4];
        sample_packed(packed, l, p, f);
        const float g2 = f[1] * f[1] + f[2] * f[2] + f[3] * f[3];
        if (g2 < 1e-24f) break;
        Vec3 move = Vec3(f[1], f[2], f[3]) * (-(f[0] - o.iso) / g2);
        const float len = norm(move);
        if (len > max_move) move *= max_move / len;
        p += move;
        if (len < stop_move) break;
      }
  }
  return it;
}


// The report's distance after, and normals that follow the moved vertices: both from one
// sample per vertex.
RegularisationReport finish_report(Mesh& mesh, const Lattice& l, const float* packed, float iso,
                                   RegularisationReport r) {
  mesh.normals.resize(mesh.positions.size());
  std::vector<std::size_t> flat;  // vertices where ρ has no gradient: the faces' normals (rare)
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    float s[4];
    sample_packed(packed, l, mesh.positions[v], s);
    r.max_distance = std::max(r.max_distance, first_order_distance(s, iso));
    const Vec3 g(s[1], s[2], s[3]);
    if (norm(g) > 1e-12f) mesh.normals[v] = -normalized(g);
    else flat.push_back(v);
  }
  if (!flat.empty()) {
    const std::vector<Vec3> face_based = vertex_normals(mesh);
    for (const std::size_t v : flat) mesh.normals[v] = face_based[v];
  }
  return r;
}

}  // namespace

float max_level_set_distance(const Mesh& mesh, const ScalarField& density, float iso) {
  const std::vector<float> packed = density.packed_with_gradient();
  float worst = 0;
  for (const Vec3& p : mesh.positions)
    worst = std::max(worst, first_order_distance(packed.data(), density.lattice, p, iso));
  return worst;
}

DeviceFloats pack_for_regularisation(const ScalarField& density) {
  DeviceFloats packed(4 * density.values.size());
  density.pack_with_gradient(packed.data());
  return packed;
}

RegularisationPlan plan_regularisation(const Mesh& mesh, const ScalarField& density,
                                       const RegularisationOptions& o) {
  o.validate();
  return plan_regularisation(mesh, density, o, pack_for_regularisation(density));
}

RegularisationPlan plan_regularisation(const Mesh& mesh, const ScalarField& density, const RegularisationOptions& o,
                                       DeviceFloats packed) {
  o.validate();
  if (packed.size() != 4 * density.values.size())
    throw std::invalid_argument("plan_regularisation: the packed lattice is not 4 floats a node of the density");
  RegularisationPlan plan;
  plan.options = o;
  plan.packed = std::move(packed);
  const Lattice& l = density.lattice;
  for (const Vec3& p : mesh.positions)
    plan.report.max_distance_before =
        std::max(plan.report.max_distance_before, first_order_distance(plan.packed.data(), l, p, o.iso));
  plan.iterate = o.iterations > 0 && !mesh.positions.empty();
  if (!plan.iterate) return plan;
  vertex_adjacency(mesh, plan.start, plan.nb);
  plan.pos4.assign(4 * mesh.positions.size(), 0.0f);
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    for (int a = 0; a < 3; ++a) plan.pos4[4 * v + std::size_t(a)] = mesh.positions[v][a];
  for (int a = 0; a < 3; ++a) plan.lattice.origin[a] = l.origin[a];
  plan.lattice.spacing = l.spacing;
  plan.lattice.nx = l.nx, plan.lattice.ny = l.ny, plan.lattice.nz = l.nz;
  plan.params = ocl::RegularisationParams{o.tension, o.rigidity, o.force_scale, o.external_weight, o.iso,
                                          o.freeze_displacement * l.spacing, o.initial_step * l.spacing,
                                          o.iterations, o.projection_steps, 0.25f * l.spacing,
                                          kProjectionStop * l.spacing};
  return plan;
}

RegularisationReport finish_regularisation(Mesh& mesh, const ScalarField& density, RegularisationPlan& plan,
                                           const ocl::RegularisationRun& run) {
  RegularisationReport r = plan.report;
  if (plan.iterate) {
    r.iterations = run.iterations;
    r.frozen = run.frozen;
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      mesh.positions[v] = Vec3(plan.pos4[4 * v], plan.pos4[4 * v + 1], plan.pos4[4 * v + 2]);
  }
  return finish_report(mesh, density.lattice, plan.packed.data(), plan.options.iso, r);
}

RegularisationReport regularise(Mesh& mesh, const ScalarField& density,
                                const RegularisationOptions& o, const ocl::Context* ctx) {
  RegularisationPlan plan = plan_regularisation(mesh, density, o);
  if (!plan.iterate) return finish_regularisation(mesh, density, plan, {});
  if (ctx)
    return finish_regularisation(mesh, density, plan,
                                 ocl::regularise(*ctx, plan.pos4, plan.start, plan.nb, plan.packed_lattice(), plan.params));
  RegularisationReport r = plan.report;
  r.iterations = regularise_serial(mesh.positions, plan.start, plan.nb, plan.packed.data(), density.lattice, o, r.frozen);
  return finish_report(mesh, density.lattice, plan.packed.data(), o.iso, r);
}

}  // namespace surfdiff
