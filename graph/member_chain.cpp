#include "graph/member_chain.hpp"

#include <tbb/parallel_invoke.h>

#include "graph/clock.hpp"
#include "graph/point_parts.hpp"
#include "nodes/error.hpp"
#include "nodes/marching_tetrahedra.hpp"
#include "nodes/opendx.hpp"

namespace surfdiff {

namespace {

// A member's potential and the atoms it belongs to (SPEC §9; one atom set per member).
struct MemberPotential {
  std::shared_ptr<const ScalarAttribute> potential;  // null: no attribute
  Structure atoms;  // the atoms the surface is to be built from
  bool from_pdb2pqr = false;
  Pdb2pqrChanges changes;
};

MemberPotential apbs_member_potential(const Structure& s, const PairOptions& o) {
  MemberPotential p;
  const ApbsMap map = apbs_potential(s, o.potential.apbs);
  p.potential = grid_attribute(map.map, "potential (apbs: " + map.map_path + ")");
  if (s.has_charges && s.has_radii) {  // PQR input: apbs ran on these very atoms
    p.atoms = s;
    return p;
  }
  p.atoms = read_pqr(map.pqr_path, o.structure);
  p.atoms.path = s.path, p.atoms.label = s.label, p.atoms.model = s.model;
  p.from_pdb2pqr = true;
  p.changes = pdb2pqr_changes(s, p.atoms);
  return p;
}

MemberPotential member_potential(const Structure& s, const PairOptions& o, const std::string& dx_path) {
  using K = PotentialOptions::Kind;
  MemberPotential p;
  switch (o.potential.kind) {
    case K::Apbs: return apbs_member_potential(s, o);
    case K::None: break;
    case K::Auto:
      if (s.has_charges) p.potential = coulomb_attribute(s, o.potential.coulomb);
      break;
    case K::Coulomb: p.potential = coulomb_attribute(s, o.potential.coulomb); break;
    case K::Dx:  // the user's map: its atoms are unknown here (the outlier count is the guard)
      if (dx_path.empty()) throw InputError("--potential", "no .dx map given for " + s.path);
      p.potential = grid_attribute(read_opendx(dx_path), "potential (dx: " + dx_path + ")");
      break;
  }
  p.atoms = s;
  return p;
}

// The regularised mesh's vertices' residues, for the pairs' residue descriptors.
void assign_surface_residues(MemberDraft& d) {
  MemberProducts& m = d.m;
  if (d.residues)
    m.surface_residues = std::make_shared<const ResidueAssignment>(
        nearest_residues_in_parts(m.surface_structure, m.surface.mesh.positions));
}

}  // namespace

void attach_pipsa_skin(MemberProducts& m, const PairOptions& o) {
  m.pipsa_skin.reset();
  if (m.potential && o.pipsa_skin)
    m.pipsa_skin = std::make_shared<const MoleculeSkin>(molecule_skin(m.surface_structure, o.density.spacing));
}

void member_input(MemberDraft& d, const Structure& s, const PairOptions& o, const std::string& dx_path) {
  MemberProducts& m = d.m;
  m.structure = s;
  d.residues = o.residues;
  double t0 = now_ms();
  MemberPotential p = member_potential(s, o, dx_path);
  m.potential = std::move(p.potential);
  m.surface_structure = std::move(p.atoms);
  m.from_pdb2pqr = p.from_pdb2pqr;
  m.pdb2pqr = std::move(p.changes);
  attach_pipsa_skin(m, o);
  m.t_potential = now_ms() - t0;

  t0 = now_ms();
  m.atoms = density_atoms(m.surface_structure, o.density);
  d.lattice = density_lattice(m.atoms, o.density);
  m.t_vol = now_ms() - t0;
}

void member_surface(MemberDraft& d, const PairOptions& o) {
  MemberProducts& m = d.m;
  double t0 = now_ms();
  if (d.density) {
    m.density = finish_gaussian_density(*d.density);
    d.density.reset();
    m.t_vol += now_ms() - t0;
  }
  t0 = now_ms();
  m.density_max = density_bound(m.density.field.values);
  RegularisationOptions ro = o.regularisation;
  ro.iso = o.density.iso;
  // The surface and the regularisation's (ρ, ∇ρ) lattice at once, on two cores where a lone
  // member has them (a CALB member at 1 Å: 3.0 and 1.1 ms). Without normals: the regularisation
  // moves the vertices and makes them (finish_regularisation).
  DeviceFloats packed;
  tbb::parallel_invoke([&] { m.surface = marching_tetrahedra(m.density.field, {o.density.iso, false}); },
                       [&] { packed = pack_for_regularisation(m.density.field); });
  if (m.surface.mesh.triangles.empty())
    throw InputError(m.structure.path, "the surface is empty at iso " + std::to_string(o.density.iso));
  d.regularisation = plan_regularisation(m.surface.mesh, m.density.field, ro, std::move(packed));
  m.t_mesh = now_ms() - t0;
}

MemberProducts member_finish(MemberDraft& d) {
  const double t0 = now_ms();
  MemberProducts& m = d.m;
  m.regularisation = finish_regularisation(m.surface.mesh, m.density.field, d.regularisation, d.regularised);
  assign_surface_residues(d);
  m.t_mesh += now_ms() - t0;
  return std::move(m);
}

// The steps in a row; the device ones wait (or run in serial C++ without ctx).
MemberProducts prepare_member(const Structure& s, const PairOptions& o, const std::string& dx_path,
                              const ocl::Context* ctx) {
  MemberDraft d;
  member_input(d, s, o, dx_path);
  double t0 = now_ms();
  d.m.density = gaussian_density(d.m.atoms, d.lattice, o.density, ctx);
  d.m.t_vol += now_ms() - t0;
  member_surface(d, o);
  t0 = now_ms();
  RegularisationPlan& r = d.regularisation;
  if (!ctx) {  // the serial reference: regularise's own loop (it plans again)
    d.m.regularisation = regularise(d.m.surface.mesh, d.m.density.field, r.options, nullptr);
    assign_surface_residues(d);
    d.m.t_mesh += now_ms() - t0;
    return std::move(d.m);
  }
  if (r.iterate) d.regularised = ocl::regularise(*ctx, r.pos4, r.start, r.nb, r.packed_lattice(), r.params);
  d.m.t_mesh += now_ms() - t0;
  return member_finish(d);
}

}  // namespace surfdiff
