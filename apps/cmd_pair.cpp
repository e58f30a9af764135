// surfdiff pair SOURCE TARGET -o DIR: map S onto T and compare (SPEC.md §2, §6–§10).
#include <chrono>
#include <cstdio>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "graph/heap_reuse.hpp"
#include "graph/pair_chain.hpp"
#include "graph/pair_output.hpp"
#include "nodes/error.hpp"
#include "opencl/context.hpp"

namespace surfdiff::app {

namespace {
struct Args {
  std::string source, target, output;
  int source_model = 1, target_model = 1;
  PairCommandOptions options;
};

Structure pick_model(const std::string& path, int model, const StructureOptions& so, const char* option) {
  std::vector<Structure> all = read_structures(path, so);
  if (model < 1 || model > int(all.size()))
    throw InputError(option, path + " has " + std::to_string(all.size()) + " model(s); got " + std::to_string(model));
  return std::move(all[std::size_t(model - 1)]);
}

int run_pair(Args& a) {
  heap_on_huge_pages();  // one pair in a fresh process: its lattices' first touch on 2 MB pages
  const PairOptions o = a.options.resolve();

  const Structure s = pick_model(a.source, a.source_model, o.structure, "--source-model");
  const Structure t = pick_model(a.target, a.target_model, o.structure, "--target-model");
  const auto t_setup0 = std::chrono::steady_clock::now();
  auto ctx = opencl_context(a.options.surface.device);
  ctx->warm_programs();
  const double t_setup = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_setup0).count();
  PairOptions source_options = o;
  source_options.pipsa_skin = false;  // only the target's skin takes part
  const MemberProducts ms = prepare_member(s, source_options, o.potential.dx_source, ctx.get());
  PairOptions target_options = o;
  target_options.residues = false;  // a target's own vertices get no residues (its mapped ones do)
  const MemberProducts mt = prepare_member(t, target_options, o.potential.dx_target, ctx.get());
  for (const MemberProducts* m : {&ms, &mt})
    if (m->from_pdb2pqr) std::printf("%s: %s\n", m->structure.label.c_str(), summary(m->pdb2pqr).c_str());
  PairResult r = compare_pair(ms, mt, o, ctx.get());
  r.times.t_setup = t_setup;
  write_pair_outputs(a.output, r, o, ctx->device().name);
  if (const std::string w = potential_warning(r); !w.empty()) std::fprintf(stderr, "%s\n", w.c_str());

  const GlobalDescriptors& d = r.global;
  std::printf("%s -> %s (device %s)\n", r.source_label.c_str(), r.target_label.c_str(), ctx->device().name.c_str());
  std::printf("alignment: RMSD %.4f A over %d atoms (%d residues%s)\n", r.alignment.rmsd,
              r.alignment.matched_atoms, r.alignment.matched_residues,
              r.alignment.by_sequence ? ", matched by sequence" : "");
  if (d.has_attribute)
    std::printf("D_phi %.4f kT/e  D_sign %.4f  G %.4f A   (all triangles: %.4f, %.4f, %.4f)\n", d.D_phi,
                d.D_sign, d.G, d.D_phi_all, d.D_sign_all, d.G_all);
  if (d.has_attribute)
    std::printf("Hodgkin SI %.4f (ED %.4f) on the mapped surface; PIPSA grid SI %.4f (ED %.4f) over %.0f skin nodes\n",
                d.SI, d.ED, d.SI_pipsa, d.ED_pipsa, d.pipsa_points);
  else
    std::printf("G %.4f A (all triangles %.4f); no potential (use --potential coulomb|apbs|dx:S,T)\n", d.G, d.G_all);
  std::printf("unmapped area %.1f A^2 (%.2f %% of %.1f A^2)\n", d.unmapped_area, 100 * d.unmapped_fraction, d.total_area);
  std::printf("#Vox %zu  #V %zu -> %zu after %d refinement level(s); GVF %d iterations, mapping %d steps (%zu unconverged)\n",
              r.lattice.voxels(), r.source_vertices, r.mapped.positions.size(), r.refinement_levels,
              r.gvf_iterations, r.map_iterations, r.map_unconverged);
  const PairTimes& tm = r.times;
  std::printf("t_vol %.1f  t_mesh %.1f  t_gvf %.1f  t_map %.1f  t_sub %.1f  t_back %.1f  t_meas %.1f  t_sum %.1f ms"
              "  (t_setup %.1f ms: device and programs, once per process)\n",
              tm.t_vol, tm.t_mesh, tm.t_gvf, tm.t_map, tm.t_sub, tm.t_back, tm.t_meas, tm.sum(), tm.t_setup);
  std::printf("wrote %s/result.json, mapped.ply, residues.csv, target_residues.pdb, target_*.defattr\n",
              a.output.c_str());
  return 0;
}
}  // namespace

Runner add_pair_command(CLI::App& app) {
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("pair", "Map the source surface onto the target and compare them");
  cmd->add_option("source", args->source, "Source structure S (PDB, mmCIF or PQR)")->required();
  cmd->add_option("target", args->target, "Target structure T")->required();
  cmd->add_option("-o,--output", args->output, "Output directory (result.json, mapped.ply)")->required();
  cmd->add_option("--source-model", args->source_model, "Model of a multi-model source file")->capture_default_str();
  cmd->add_option("--target-model", args->target_model, "Model of a multi-model target file")->capture_default_str();
  add_pair_options(*cmd, args->options);
  return [args]() { return run_pair(*args); };
}

}  // namespace surfdiff::app
