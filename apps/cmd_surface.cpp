// surfdiff surface IN -o OUT.ply: the molecular surface of one structure (SPEC.md §1, §3–§5).
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "graph/pair_chain.hpp"
#include "nodes/error.hpp"
#include "nodes/gaussian_density.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/ply.hpp"
#include "nodes/regularisation.hpp"
#include "nodes/structure.hpp"
#include "opencl/context.hpp"

namespace surfdiff::app {

namespace {
struct Args {
  std::string input, output, vdb, potential = "none", apbs_cache;
  float potential_offset = 0.0f;
  int model = 1;
  SurfaceOptions surface;
};

// The pair options a member's products depend on: the surface's, and the potential's (apbs
// builds the surface from pdb2pqr's atoms), so that the mesh is the one a pair would use.
PairOptions member_options(const Args& a) {
  PairOptions o;
  o.structure = a.surface.structure;
  o.density = a.surface.density;
  o.regularisation = a.surface.regularisation;
  const PotentialOptions p = parse_potential(a.potential);
  if (p.kind == PotentialOptions::Kind::Dx)
    throw InputError("--potential", "surface takes none, auto, coulomb or apbs (a dx: map belongs to a pair)");
  o.potential.kind = p.kind;
  o.potential.apbs.cache_dir = a.apbs_cache;
  o.potential.offset = a.potential_offset;
  o.validate();
  return o;
}

PlyData surface_ply(const MemberProducts& m, const Args& a, std::size_t models) {
  PlyData ply;
  ply.mesh = m.surface.mesh;
  ply.comments = {"source " + m.structure.path + (models > 1 ? " model " + std::to_string(a.model) : ""),
                  "spacing " + std::to_string(a.surface.density.spacing) + " iso " +
                      std::to_string(a.surface.density.iso) + " radius_scale " +
                      std::to_string(a.surface.density.radius_scale) + " cutoff_sigma " +
                      std::to_string(a.surface.density.cutoff_sigma)};
  if (m.from_pdb2pqr) ply.comments.push_back("atoms from pdb2pqr: " + summary(m.pdb2pqr));
  if (m.potential) {
    const std::vector<Vec3> at = offset_along_normals(m.surface.mesh.positions, m.density.field, a.potential_offset);
    ply.vertex_properties.push_back({"phi", sample_all(*m.potential, at, m.structure.path)});
  }
  return ply;
}

int run_surface(const Args& a) {
  const PairOptions o = member_options(a);
  const std::vector<Structure> members = read_structures(a.input, a.surface.structure);
  if (a.model < 1 || a.model > int(members.size()))
    throw InputError("--model", a.input + " has " + std::to_string(members.size()) +
                                    " model(s); got " + std::to_string(a.model));
  const Structure& s = members[std::size_t(a.model - 1)];
  auto ctx = opencl_context(a.surface.device);
  const MemberProducts m = prepare_member(s, o, "", ctx.get());
  const Surface& surface = m.surface;
  const Lattice& lattice = m.density.field.lattice;

  write_ply(a.output, surface_ply(m, a, members.size()));
  const SparseDensity sparse = sparse_density(m.density);
  if (!a.vdb.empty()) write_vdb(sparse, a.vdb);

  const MeshTopology topo = mesh_topology(surface.mesh);
  if (m.from_pdb2pqr) std::printf("%s: %s\n", s.label.c_str(), summary(m.pdb2pqr).c_str());
  std::printf("%s: %zu atoms on the surface (of %zu%s), device %s\n", s.label.c_str(), m.atoms.size(),
              m.surface_structure.atoms.size(), m.from_pdb2pqr ? " in pdb2pqr's PQR" : "",
              ctx->device().name.c_str());
  std::printf("#Vox %zu (%d x %d x %d, spacing %.3f A; %zu stored in the OpenVDB grid)\n",
              lattice.voxels(), lattice.nx, lattice.ny, lattice.nz, lattice.spacing,
              sparse.active_voxels);
  std::printf("#V %zu  #triangles %zu  area %.1f A^2  components %d  genus %d\n",
              surface.mesh.positions.size(), surface.mesh.triangles.size(), surface_area(surface.mesh),
              topo.components, topo.genus());
  std::printf("regularisation: %d iterations, max distance to the level set %.4f A (%.4f spacing)\n",
              m.regularisation.iterations, m.regularisation.max_distance,
              m.regularisation.max_distance / lattice.spacing);
  std::printf("t_vol %.1f ms  t_mesh %.1f ms\n", m.t_vol, m.t_mesh);
  if (m.potential) std::printf("t_potential %.1f ms (vertex property phi, kT/e)\n", m.t_potential);
  std::printf("wrote %s\n", a.output.c_str());
  return 0;
}
}  // namespace

Runner add_surface_command(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("surface", "Compute the molecular surface of a structure and write a PLY mesh");
  cmd->add_option("input", args->input, "PDB, mmCIF or PQR file")->required();
  cmd->add_option("-o,--output", args->output, "Output mesh (.ply)")->required();
  cmd->add_option("--model", args->model, "Model of a multi-model file (1-based)")->capture_default_str();
  cmd->add_option("--vdb", args->vdb, "Also write the density as an OpenVDB grid");
  cmd->add_option("--potential", args->potential,
                  "none | auto | coulomb | apbs: also sample φ (vertex property phi); apbs builds the "
                  "surface from pdb2pqr's atoms, as a pair does")
      ->capture_default_str();
  cmd->add_option("--potential-offset", args->potential_offset, "Sample φ this far (Å) outside the surface")
      ->capture_default_str();
  cmd->add_option("--apbs-cache", args->apbs_cache, "Cache directory for APBS maps");
  add_surface_options(*cmd, args->surface);
  return [args]() { return run_surface(*args); };
}

}  // namespace surfdiff::app
