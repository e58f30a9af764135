#include "graph/pair_stages.hpp"

#include <cstdio>
#include <optional>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include "graph/clock.hpp"
#include "graph/point_parts.hpp"
#include "nodes/error.hpp"
#include "nodes/pair_lattice.hpp"
#include "nodes/pipsa_similarity.hpp"

namespace surfdiff {

MappingOptions mapping_options(const PairOptions& o) {
  MappingOptions mo = o.mapping;
  mo.iso = o.density.iso;
  return mo;
}

MappingOptions mapping_options(const PairOptions& o, float reach_max) {
  MappingOptions mo = mapping_options(o);
  mo.reach_max = reach_max;
  return mo;
}

namespace {

void check_voxel_budget(const MemberProducts& S, const MemberProducts& T, const Lattice& l,
                        const PairOptions& o) {
  if (l.voxels() <= o.density.max_voxels) return;
  throw InputError("--max-voxels", "the pair lattice of " + S.structure.path + " and " +
                                       T.structure.path + " would have " +
                                       std::to_string(l.voxels()) + " voxels (about " +
                                       std::to_string(l.voxels() * 4 / 1000000) +
                                       " MB per float field), more than the budget of " +
                                       std::to_string(o.density.max_voxels) + "; raise --max-voxels");
}

}  // namespace

PairAlignment align_stage(const MemberProducts& S, const MemberProducts& T, const PairOptions& o) {
  PairAlignment a;
  const double t0 = now_ms();
  if (o.align) a.alignment = align(S.structure, T.structure, o.alignment);
  a.t_align = now_ms() - t0;
  return a;
}

PairGeometry lattice_stage(const MemberProducts& S, const MemberProducts& T, const PairAlignment& a,
                           const PairOptions& o) {
  PairGeometry g;
  const double t0 = now_ms();
  const RigidTransform& R = a.alignment.source_to_target;
  g.lattice = pair_lattice(T.density.field.lattice, S.atoms, R, o.density);
  check_voxel_budget(S, T, g.lattice, o);
  // T copied into place beside S resampled plane by plane, on the cores a lone pair has (CALB
  // at 1 Å: 1.5 and 3.7 ms of CPU).
  g.density_S.lattice = g.lattice;
  g.density_S.values.resize(g.lattice.voxels());
  tbb::parallel_invoke(
      [&] {
        g.density_T = embed(T.density.field, g.lattice);
        g.active_T = embed_active_cells(T.density.field, T.surface.active, T.surface.iso, g.density_T, o.density.iso);
      },
      [&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, g.lattice.nz, 8), [&](const tbb::blocked_range<int>& planes) {
          resample_planes(S.density.field, R, g.density_S, planes.begin(), planes.end());
        });
      });
  g.active_S = active_cells(g.density_S, o.density.iso);
  g.max_S = S.density_max, g.max_T = T.density_max;
  g.t_lattice = now_ms() - t0;
  return g;
}

PairField gvf_stage(const PairGeometry& g, const PairOptions& o, const ocl::Context* ctx) {
  PairField f;
  const double t0 = now_ms();
  f.gvf = two_way_gvf(g.density_S, g.active_S, g.density_T, g.active_T, o.gvf, ctx);
  f.t_gvf = now_ms() - t0;
  return f;
}

PairMapping map_start(const MemberProducts& S, const PairAlignment& a) {
  PairMapping m;
  const RigidTransform& R = a.alignment.source_to_target;
  const Mesh& source_mesh = S.surface.mesh;
  m.source_vertices = source_mesh.positions.size();
  m.source_in_T.resize(source_mesh.positions.size());
  for (std::size_t v = 0; v < m.source_in_T.size(); ++v) m.source_in_T[v] = R.apply(source_mesh.positions[v]);
  m.mapped.triangles = source_mesh.triangles;
  return m;
}

void map_finish(PairMapping& m, VertexPaths paths) {
  m.map_iterations = paths.iterations, m.map_unconverged = paths.unconverged;
  m.mapped.positions = std::move(paths.position);
  m.g = std::move(paths.g);
  m.converged = std::move(paths.converged);
}

PairMapping map_stage(const MemberProducts& S, const PairAlignment& a, const PairGeometry& g,
                      const PairField& f, const PairOptions& o, const ocl::Context* ctx) {
  const double t0 = now_ms();
  PairMapping m = map_start(S, a);
  map_finish(m, deform_onto(m.source_in_T, f.gvf, g.density_T, mapping_options(o, g.max_T), ctx));
  m.t_map = now_ms() - t0;
  return m;
}

std::optional<RefineLevel> refine_split(PairMapping& m, const PairGeometry& g, const PairOptions& o) {
  if (m.refinement_levels >= o.refinement.max_level) return std::nullopt;
  const double t0 = now_ms();
  Subdivision sub = subdivide(m.mapped.positions, m.mapped.triangles, o.refinement.max_edge * g.lattice.spacing);
  RefineLevel level;
  level.midpoints.resize(sub.edge_parents.size());
  for (std::size_t e = 0; e < level.midpoints.size(); ++e)
    level.midpoints[e] =
        (m.mapped.positions[sub.edge_parents[e][0]] + m.mapped.positions[sub.edge_parents[e][1]]) * 0.5f;
  level.triangles = std::move(sub.triangles);
  m.t_sub += now_ms() - t0;
  if (level.midpoints.empty()) return std::nullopt;
  return level;
}

void refine_append(PairMapping& m, RefineLevel level, const VertexPaths& onto_T, const VertexPaths& back_to_S) {
  const double t0 = now_ms();
  for (std::size_t e = 0; e < level.midpoints.size(); ++e) {
    m.mapped.positions.push_back(onto_T.position[e]);
    m.source_in_T.push_back(back_to_S.position[e]);
    m.g.push_back(back_to_S.g[e]);
    m.converged.push_back(onto_T.converged[e] && back_to_S.converged[e]);
  }
  m.mapped.triangles = std::move(level.triangles);
  m.refined_vertices += level.midpoints.size();
  m.backtrack_unconverged += back_to_S.unconverged;
  ++m.refinement_levels;
  m.t_sub += now_ms() - t0;
}

PairMapping refine_stage(const PairMapping& in, const PairGeometry& g, const PairField& f,
                         const PairOptions& o, const ocl::Context* ctx) {
  PairMapping m = in;
  while (std::optional<RefineLevel> level = refine_split(m, g, o)) {
    const double t0 = now_ms();
    const VertexPaths onto_T = deform_onto(level->midpoints, f.gvf, g.density_T, mapping_options(o, g.max_T), ctx);
    const VertexPaths back_to_S =
        deform_onto(onto_T.position, f.gvf, g.density_S, mapping_options(o, g.max_S), ctx);
    m.t_back += now_ms() - t0;
    refine_append(m, std::move(*level), onto_T, back_to_S);
  }
  return m;
}

namespace {

// "LABEL CHAIN:RESNUM NAME d A": the atom nearest to the sample of the worst |φ| vertex.
std::string worst_atom_text(const PairResult& r, const MemberProducts& S, const MemberProducts& T, float offset) {
  const bool on_source = r.outliers.worst_on_source;
  const MemberProducts& m = on_source ? S : T;
  const Vec3 p = on_source ? r.source_positions[r.outliers.worst_vertex] : r.mapped.positions[r.outliers.worst_vertex];
  const Vec3 sample = offset_along_normals({p}, m.density.field, offset)[0];
  float d = 0;
  const Atom& a = m.surface_structure.atoms[nearest_atom(m.surface_structure, sample, &d)];
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s %s%s%s%d %s %.2f A", m.structure.label.c_str(), a.chain.c_str(),
                a.chain.empty() ? "" : ":", a.residue.c_str(), a.seqid, a.name.c_str(), double(d));
  return buf;
}

// φ at both ends of every path (offset along the members' normals), with the outlier count;
// returns {φ_S, φ_T}, both empty without a potential.
std::pair<std::vector<float>, std::vector<float>> sample_potentials_pair(PairResult& r, const MemberProducts& S,
                                                                         const MemberProducts& T, const PairOptions& o) {
  std::vector<float> phi_S, phi_T;
  if (S.potential && T.potential) {
    const float offset = o.potential.offset;
    phi_S = sample_all(AttributeInParts(*S.potential),
                       offset_along_normals(r.source_positions, S.density.field, offset), S.structure.path);
    phi_T = sample_all(AttributeInParts(*T.potential),
                       offset_along_normals(r.mapped.positions, T.density.field, offset), T.structure.path);
    r.outliers = potential_outliers(phi_S, phi_T, o.potential.outlier_bound);
    if (r.outliers.count() > 0) r.worst_atom = worst_atom_text(r, S, T, offset);
  } else if ((S.potential || T.potential) && o.potential.kind != PotentialOptions::Kind::Auto) {
    throw InputError("--potential", "only one of " + S.structure.path + " and " + T.structure.path +
                                        " has a potential");
  }
  return {std::move(phi_S), std::move(phi_T)};
}

// Each point goes to the residue of the nearest atom the surface was built from (a rebuilt side
// chain's own residue); the PDB written is the input's. The source's first vertices are its own
// mesh's, whose residues the member keeps (MemberProducts::surface_residues). The searches need
// only the positions, so they run beside PIPSA's index and the descriptors; residues_of() then
// gathers them.
struct PairResidues {
  ResidueAssignment target, source;
};

ResidueAssignment nearest_source_residues(const PairResult& r, const MemberProducts& S) {
  return S.surface_residues ? nearest_residues(S.surface_structure, r.source_positions, *S.surface_residues)
                            : nearest_residues(S.surface_structure, r.source_positions);
}

void residues_of(PairResult& r, const PairResidues& a, const MemberProducts& T) {
  tbb::parallel_invoke([&] { r.target_residues = residue_descriptors(a.target, r.mapped, r.unmapped, r.local); },
                       [&] {
                         const Mesh source{r.source_positions, {}, r.mapped.triangles};
                         r.source_residues = residue_descriptors(a.source, source, r.unmapped, r.local);
                       });
  r.target_structure = T.structure;
}

// SI_pipsa and ED_pipsa on the skins of the atoms the potentials were computed for (pdb2pqr's,
// with --potential apbs); the target's skin as its member kept it when of this spacing. The
// potentials are sampled in parts at once (AttributeInParts), as are the vertices' below.
PipsaSimilarity pipsa_of(const MemberProducts& S, const MemberProducts& T, const RigidTransform& R, float spacing) {
  const bool kept = T.pipsa_skin && T.pipsa_skin->lattice.spacing == spacing;
  const AttributeInParts phi_S(*S.potential), phi_T(*T.potential);
  return kept ? pipsa_similarity(S.surface_structure, phi_S, *T.pipsa_skin, phi_T, R)
              : pipsa_similarity(S.surface_structure, phi_S, T.surface_structure, phi_T, R, spacing);
}

// Each mapped vertex's place on the source, in the source's frame: its own mesh's vertices,
// then the vertices refinement added (moved back from T's frame).
std::vector<Vec3> source_positions(const Mesh& source_mesh, const PairMapping& m, const RigidTransform& R) {
  std::vector<Vec3> p(m.mapped.positions.size());
  for (std::size_t v = 0; v < p.size(); ++v)
    p[v] = v < source_mesh.positions.size() ? source_mesh.positions[v] : R.apply_inverse(m.source_in_T[v]);
  return p;
}

// The run's counters and the stages' times, as PairResult keeps them.
void fill_counters(PairResult& r, const PairAlignment& a, const PairGeometry& g, const PairField& f,
                   const PairMapping& m) {
  r.alignment = a.alignment;
  r.lattice = g.lattice;
  r.gvf_iterations = f.gvf.iterations, r.gvf_residual = f.gvf.residual;
  r.border_source = f.gvf.border_source, r.border_target = f.gvf.border_target, r.border_both = f.gvf.border_both;
  r.source_vertices = m.source_vertices;
  r.map_iterations = m.map_iterations, r.map_unconverged = m.map_unconverged;
  r.refinement_levels = m.refinement_levels;
  r.refined_vertices = m.refined_vertices, r.backtrack_unconverged = m.backtrack_unconverged;
  r.times.t_mesh = a.t_align, r.times.t_vol = g.t_lattice, r.times.t_gvf = f.t_gvf;
  r.times.t_map = m.t_map, r.times.t_sub = m.t_sub, r.times.t_back = m.t_back;
}

}  // namespace

PairResult measure_stage(const MemberProducts& S, const MemberProducts& T, const PairAlignment& a,
                         const PairGeometry& g, const PairField& f, const PairMapping& m,
                         const PairOptions& o, bool include_member_times) {
  PairResult r;
  r.source_label = S.structure.label, r.target_label = T.structure.label;
  r.source_path = S.structure.path, r.target_path = T.structure.path;
  if (S.from_pdb2pqr) r.source_pdb2pqr = S.pdb2pqr;
  if (T.from_pdb2pqr) r.target_pdb2pqr = T.pdb2pqr;
  fill_counters(r, a, g, f, m);
  const double t0 = now_ms();
  const RigidTransform& R = a.alignment.source_to_target;
  const Mesh& source_mesh = S.surface.mesh;
  r.mapped = m.mapped;
  r.converged = m.converged;
  r.source_positions = source_positions(source_mesh, m, R);
  // Four TBB tasks, so that a lone pair's measure spreads over the cores: PIPSA's index (7 ms of
  // a CALB pair at 1 Å), the residue search on the target's points (4.4 ms, in two halves that
  // run at once) and on the source's (0.5 ms: most of its points are its mesh's, whose residues
  // the member keeps), the descriptors (5 ms); then the residues' descriptors, target and source
  // at once. The results do not depend on which core ran what: each task writes its own members
  // of r (the searches read only positions, where the descriptors write r.mapped.normals).
  std::optional<PipsaSimilarity> pipsa;
  PairResidues residues;
  tbb::parallel_invoke(
      [&] {
        if (S.potential && T.potential) pipsa = pipsa_of(S, T, R, r.lattice.spacing);
      },
      [&] {
        if (o.residues) residues.target = nearest_residues_in_parts(T.surface_structure, r.mapped.positions);
      },
      [&] {
        if (o.residues) residues.source = nearest_source_residues(r, S);
      },
      [&] {
        r.unmapped = unmapped_triangles(r.mapped, r.lattice, g.active_T, o.unmapped);
        auto phi = sample_potentials_pair(r, S, T, o);
        r.local = local_descriptors(std::move(phi.first), std::move(phi.second), std::vector<float>(m.g));
        r.global = global_descriptors(r.mapped, r.local, r.unmapped);
        r.mapped.normals = vertex_normals(r.mapped);
      });
  if (o.residues) residues_of(r, residues, T);
  r.global.RMSD = r.alignment.rmsd;
  if (r.global.has_attribute && pipsa)
    r.global.SI_pipsa = pipsa->SI, r.global.ED_pipsa = pipsa->ED, r.global.pipsa_points = double(pipsa->points);
  r.times.t_meas = now_ms() - t0;
  if (include_member_times) {
    r.times.t_vol += S.t_vol + T.t_vol;
    r.times.t_mesh += S.t_mesh + T.t_mesh;
  }
  return r;
}

}  // namespace surfdiff
