#include "graph/pair_output.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "graph/residue_output.hpp"
#include "nodes/atomic_file.hpp"
#include "nodes/colour_map.hpp"
#include "nodes/descriptor_table.hpp"
#include "nodes/error.hpp"
#include "nodes/ply.hpp"
#include "nodes/vtp.hpp"

namespace surfdiff {

using nlohmann::json;

namespace {

json number_or_null(double v, bool present) { return present && std::isfinite(v) ? json(v) : json(nullptr); }

// Every descriptor of the table by name (null where undefined), and "units": name → unit.
json descriptors_json(const GlobalDescriptors& d) {
  json j = json::object(), units = json::object();
  for (const DescriptorEntry& e : descriptor_table()) {
    const double v = descriptor_value(e, d);
    j[e.name] = number_or_null(v, true);
    if (*e.unit) units[e.name] = e.unit;
  }
  j["units"] = units;
  return j;
}

}  // namespace

json pdb2pqr_json(const Pdb2pqrChanges& c) {
  return {{"atoms_rebuilt", c.atoms_rebuilt}, {"rebuilt_residues", c.rebuilt_residues},
          {"hydrogens_added", c.hydrogens_added}, {"atoms_moved", c.atoms_moved},
          {"dropped_residues", c.dropped_residues}, {"dropped_names", c.dropped_names},
          {"input_atoms", c.input_atoms}, {"pqr_atoms", c.pqr_atoms}, {"summary", summary(c)}};
}

namespace {

json member_json(const std::string& path, const std::string& label, const std::optional<Pdb2pqrChanges>& c) {
  json j = {{"path", path}, {"label", label}};
  if (c) j["pdb2pqr"] = pdb2pqr_json(*c);
  return j;
}

json potential_check_json(const PairResult& r, const PairOptions& o) {
  if (!r.global.has_attribute) return nullptr;
  const PotentialOutliers& x = r.outliers;
  return {{"offset", o.potential.offset}, {"bound", x.bound},
          {"vertices_above_bound", {{"source", x.source}, {"target", x.target}}},
          {"max_abs_phi", std::fabs(x.worst_value)},
          {"worst_side", x.worst_on_source ? "source" : "target"}, {"worst_vertex", x.worst_vertex},
          {"worst_atom", r.worst_atom.empty() ? json(nullptr) : json(r.worst_atom)}};
}

}  // namespace

json pair_options_json(const PairOptions& o) {
  return {
      {"density", {{"spacing", o.density.spacing}, {"iso", o.density.iso},
                   {"radius_scale", o.density.radius_scale}, {"cutoff_sigma", o.density.cutoff_sigma},
                   {"padding_voxels", o.density.padding_voxels},
                   {"include_hydrogens", o.density.include_hydrogens}}},
      {"structure", {{"keep_waters", o.structure.keep_waters}, {"keep_hetero", o.structure.keep_hetero},
                     {"chains", o.structure.chains}}},
      {"regularisation", {{"iterations", o.regularisation.iterations}, {"tension", o.regularisation.tension},
                          {"rigidity", o.regularisation.rigidity}, {"force_scale", o.regularisation.force_scale},
                          {"external_weight", o.regularisation.external_weight},
                          {"projection_steps", o.regularisation.projection_steps}}},
      {"alignment", {{"enabled", o.align}, {"atoms", to_string(o.alignment.atoms)}}},
      {"gvf", {{"iterations", o.gvf.iterations}, {"dt", o.gvf.dt}, {"tolerance", o.gvf.tolerance}}},
      {"mapping", {{"initial_step", o.mapping.initial_step}, {"freeze_step", o.mapping.freeze_step},
                   {"max_iterations", o.mapping.max_iterations}}},
      {"refinement", {{"max_level", o.refinement.max_level}, {"max_edge", o.refinement.max_edge}}},
      {"unmapped", {{"tolerance", o.unmapped.tolerance}}},
      {"potential", {{"kind", to_string(o.potential.kind)}, {"dx_source", o.potential.dx_source},
                     {"dx_target", o.potential.dx_target}, {"offset", o.potential.offset}}},
  };
}

namespace {

// j[section][key] into value when present; InputError(where, "section.key: ...") for a wrong type.
template <class T>
void read_into(const json& j, const char* section, const char* key, T& value, const std::string& where) {
  if (!j.contains(section)) return;
  const json& s = j[section];
  if (!s.is_object()) throw InputError(where, std::string(section) + ": expected an object");
  if (!s.contains(key) || s[key].is_null()) return;
  try {
    value = s[key].get<T>();
  } catch (const std::exception&) {
    throw InputError(where, std::string(section) + "." + key + ": wrong type (" + s[key].dump() + ")");
  }
}

}  // namespace

PairOptions pair_options_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "the parameters are not a JSON object");
  PairOptions o;
  read_into(j, "density", "spacing", o.density.spacing, where);
  read_into(j, "density", "iso", o.density.iso, where);
  read_into(j, "density", "radius_scale", o.density.radius_scale, where);
  read_into(j, "density", "cutoff_sigma", o.density.cutoff_sigma, where);
  read_into(j, "density", "padding_voxels", o.density.padding_voxels, where);
  read_into(j, "density", "include_hydrogens", o.density.include_hydrogens, where);
  read_into(j, "structure", "keep_waters", o.structure.keep_waters, where);
  read_into(j, "structure", "keep_hetero", o.structure.keep_hetero, where);
  read_into(j, "structure", "chains", o.structure.chains, where);
  read_into(j, "regularisation", "iterations", o.regularisation.iterations, where);
  read_into(j, "regularisation", "tension", o.regularisation.tension, where);
  read_into(j, "regularisation", "rigidity", o.regularisation.rigidity, where);
  read_into(j, "regularisation", "force_scale", o.regularisation.force_scale, where);
  read_into(j, "regularisation", "external_weight", o.regularisation.external_weight, where);
  read_into(j, "regularisation", "projection_steps", o.regularisation.projection_steps, where);
  o.regularisation.iso = o.density.iso;
  read_into(j, "alignment", "enabled", o.align, where);
  std::string atoms = to_string(o.alignment.atoms);
  read_into(j, "alignment", "atoms", atoms, where);
  try {
    o.alignment.atoms = parse_alignment_atoms(atoms, where);
  } catch (const InputError&) {
    throw InputError(where, "alignment.atoms: unknown atom set '" + atoms + "'");
  }
  read_into(j, "gvf", "iterations", o.gvf.iterations, where);
  read_into(j, "gvf", "dt", o.gvf.dt, where);
  read_into(j, "gvf", "tolerance", o.gvf.tolerance, where);
  read_into(j, "mapping", "initial_step", o.mapping.initial_step, where);
  read_into(j, "mapping", "freeze_step", o.mapping.freeze_step, where);
  read_into(j, "mapping", "max_iterations", o.mapping.max_iterations, where);
  o.mapping.iso = o.density.iso;
  read_into(j, "refinement", "max_level", o.refinement.max_level, where);
  read_into(j, "refinement", "max_edge", o.refinement.max_edge, where);
  read_into(j, "unmapped", "tolerance", o.unmapped.tolerance, where);
  std::string kind = to_string(o.potential.kind);
  read_into(j, "potential", "kind", kind, where);
  bool known = false;
  for (PotentialOptions::Kind k : {PotentialOptions::Kind::Auto, PotentialOptions::Kind::None, PotentialOptions::Kind::Dx,
                                   PotentialOptions::Kind::Coulomb, PotentialOptions::Kind::Apbs})
    if (kind == to_string(k)) o.potential.kind = k, known = true;
  if (!known) throw InputError(where, "potential.kind: unknown kind '" + kind + "'");
  read_into(j, "potential", "dx_source", o.potential.dx_source, where);
  read_into(j, "potential", "dx_target", o.potential.dx_target, where);
  read_into(j, "potential", "offset", o.potential.offset, where);
  return o;
}

json pair_result_json(const PairResult& r, const PairOptions& o, const std::string& device) {
  const GlobalDescriptors& d = r.global;
  const RigidTransform& x = r.alignment.source_to_target;
  json rotation = json::array();
  for (int i = 0; i < 3; ++i) rotation.push_back({x.r[i][0], x.r[i][1], x.r[i][2]});
  const PairTimes& t = r.times;
  return {
      {"source", member_json(r.source_path, r.source_label, r.source_pdb2pqr)},
      {"target", member_json(r.target_path, r.target_label, r.target_pdb2pqr)},
      {"potential_check", potential_check_json(r, o)},
      {"descriptors", descriptors_json(d)},
      {"alignment",
       {{"rmsd", r.alignment.rmsd}, {"matched_atoms", r.alignment.matched_atoms},
        {"matched_residues", r.alignment.matched_residues}, {"by_sequence", r.alignment.by_sequence},
        {"atoms", to_string(o.alignment.atoms)}, {"rotation", rotation},
        {"translation", {x.t.x, x.t.y, x.t.z}}}},
      {"counts",
       {{"#Vox", r.lattice.voxels()}, {"#V", r.source_vertices}, {"vertices_after_refinement", r.mapped.positions.size()},
        {"triangles", d.triangles}, {"unmapped_triangles", d.unmapped_triangles},
        {"lattice", {r.lattice.nx, r.lattice.ny, r.lattice.nz}}}},
      {"gvf", {{"iterations", r.gvf_iterations}, {"residual", r.gvf_residual},
               {"border_source", r.border_source}, {"border_target", r.border_target},
               {"border_both", r.border_both}}},
      {"mapping", {{"iterations", r.map_iterations}, {"unconverged", r.map_unconverged}}},
      {"refinement", {{"levels", r.refinement_levels}, {"new_vertices", r.refined_vertices},
                      {"backtrack_unconverged", r.backtrack_unconverged}}},
      {"times_ms", {{"t_vol", t.t_vol}, {"t_mesh", t.t_mesh}, {"t_gvf", t.t_gvf}, {"t_map", t.t_map},
                    {"t_sub", t.t_sub}, {"t_back", t.t_back}, {"t_meas", t.t_meas}, {"t_sum", t.sum()},
                    {"t_setup", t.t_setup}}},
      {"parameters", pair_options_json(o)},
      {"device", device},
  };
}

void write_pair_outputs(const std::string& dir, const PairResult& r, const PairOptions& o,
                        const std::string& device) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create output directory (" + ec.message() + ")");

  PlyData ply;
  ply.mesh = r.mapped;
  ply.comments = {"surfdiff mapped surface: " + r.source_label + " onto " + r.target_label +
                  " (target frame, A)"};
  const std::size_t nv = r.mapped.positions.size();
  if (r.global.has_attribute) {
    ply.vertex_properties.push_back({"phi_source", r.local.phi_source});
    ply.vertex_properties.push_back({"phi_target", r.local.phi_target});
    ply.vertex_properties.push_back({"d_phi", r.local.d_phi});
    ply.vertex_properties.push_back({"d_sign", r.local.d_sign});
  }
  ply.vertex_properties.push_back({"g", r.local.g});
  PlyProperty vertex_unmapped{"unmapped", std::vector<float>(nv, 1.0f)};
  for (std::size_t t = 0; t < r.mapped.triangles.size(); ++t)
    if (!r.unmapped[t])
      for (std::uint32_t v : r.mapped.triangles[t]) vertex_unmapped.values[v] = 0.0f;
  ply.vertex_properties.push_back(std::move(vertex_unmapped));
  PlyProperty sx{"source_x", std::vector<float>(nv)}, sy{"source_y", std::vector<float>(nv)},
      sz{"source_z", std::vector<float>(nv)};
  for (std::size_t v = 0; v < nv; ++v)
    sx.values[v] = r.source_positions[v].x, sy.values[v] = r.source_positions[v].y,
    sz.values[v] = r.source_positions[v].z;
  ply.vertex_properties.push_back(std::move(sx));
  ply.vertex_properties.push_back(std::move(sy));
  ply.vertex_properties.push_back(std::move(sz));
  // Per-face unmapped goes to mapped.vtp only: meshio reads no PLY with face properties.
  VtpData vtp = vtp_from_ply(ply);
  vtp.cell_data.push_back({"unmapped", 1, std::vector<float>(r.unmapped.begin(), r.unmapped.end())});
  ply.vertex_colours = difference_colours(r.global.has_attribute ? r.local.d_phi : r.local.g,
                                          ply.vertex_property("unmapped")->values);
  write_ply(dir + "/mapped.ply", ply);
  try {
    write_vtp(dir + "/mapped.vtp", vtp);
  } catch (...) {  // no mapped.ply without its mapped.vtp (a full disk, say)
    std::filesystem::remove(dir + "/mapped.ply", ec);
    throw;
  }
  write_residue_outputs(dir, r);

  write_file_atomically(dir + "/result.json", pair_result_json(r, o, device).dump(2) + "\n");
}

}  // namespace surfdiff
