// surfdiff surface IN -o OUT.ply: the molecular surface of one structure (SPEC.md §1, §3–§5).
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"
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
  std::string input, output, vdb;
  int model = 1;
  SurfaceOptions surface;
};

int run_surface(const Args& a) {
  a.surface.density.validate();
  a.surface.regularisation.validate();
  const std::vector<Structure> members = read_structures(a.input, a.surface.structure);
  if (a.model < 1 || a.model > int(members.size()))
    throw InputError("--model", a.input + " has " + std::to_string(members.size()) +
                                    " model(s); got " + std::to_string(a.model));
  const Structure& s = members[std::size_t(a.model - 1)];
  auto ctx = opencl_context(a.surface.device);

  double t0 = now_ms();
  const auto atoms = density_atoms(s, a.surface.density);
  const Lattice lattice = density_lattice(atoms, a.surface.density);
  const Density density = gaussian_density(atoms, lattice, a.surface.density, ctx.get());
  const double t_vol = ms_since(t0);

  t0 = now_ms();
  Surface surface = marching_tetrahedra(density.field, {a.surface.density.iso});
  RegularisationOptions ro = a.surface.regularisation;
  ro.iso = a.surface.density.iso;
  const RegularisationReport reg = regularise(surface.mesh, density.field, ro, ctx.get());
  const double t_mesh = ms_since(t0);
  if (surface.mesh.triangles.empty())
    throw InputError(a.input, "the surface is empty at iso " + std::to_string(ro.iso));

  PlyData ply;
  ply.mesh = surface.mesh;
  ply.comments = {"source " + s.path + (members.size() > 1 ? " model " + std::to_string(a.model) : ""),
                  "spacing " + std::to_string(a.surface.density.spacing) + " iso " +
                      std::to_string(a.surface.density.iso) + " radius_scale " +
                      std::to_string(a.surface.density.radius_scale) + " cutoff_sigma " +
                      std::to_string(a.surface.density.cutoff_sigma)};
  write_ply(a.output, ply);
  if (!a.vdb.empty()) write_vdb(density, a.vdb);

  const MeshTopology topo = mesh_topology(surface.mesh);
  std::printf("%s: %zu atoms on the surface (of %zu), device %s\n", s.label.c_str(), atoms.size(),
              s.atoms.size(), ctx->device().name.c_str());
  std::printf("#Vox %zu (%d x %d x %d, spacing %.3f A; %zu stored in the OpenVDB grid)\n",
              lattice.voxels(), lattice.nx, lattice.ny, lattice.nz, lattice.spacing,
              density.vdb_active_voxels);
  std::printf("#V %zu  #triangles %zu  area %.1f A^2  components %d  genus %d\n",
              surface.mesh.positions.size(), surface.mesh.triangles.size(), surface_area(surface.mesh),
              topo.components, topo.genus());
  std::printf("regularisation: %d iterations, max distance to the level set %.4f A (%.4f spacing)\n",
              reg.iterations, reg.max_distance, reg.max_distance / lattice.spacing);
  std::printf("t_vol %.1f ms  t_mesh %.1f ms\n", t_vol, t_mesh);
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
  add_surface_options(*cmd, args->surface);
  return [args]() { return run_surface(*args); };
}

}  // namespace surfdiff::app
