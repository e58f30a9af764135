// The member chain of SPEC.md §2–5 and §9 (structure → potential → density → surface:
// marching tetrahedra + regularisation) cut into the steps the member stages run
// (graph/stage_nodes.hpp): host steps around two device steps, the density and the
// regularisation's iterations, which a stage enqueues and does not wait for. prepare_member
// (graph/pair_chain.hpp) runs the same steps in a row and waits for the device.
#pragma once

#include <memory>
#include <string>

#include "graph/pair_chain.hpp"

namespace surfdiff {

// A member between its stages, filled step by step; one stage holds it at a time.
struct MemberDraft {
  MemberProducts m;
  Lattice lattice;                          // the density's (member_input)
  std::unique_ptr<DensityPending> density;  // in flight on a device (the density step)
  RegularisationPlan regularisation;        // member_surface's; pos4 moves on the device
  ocl::RegularisationRun regularised;       // what the device iterations reported
  double t_enqueued = 0;                    // ms (graph/clock.hpp): the last device step's enqueue
  bool residues = false;                    // the options' residues: member_finish assigns them
};

// Host: the potential first (with pdb2pqr it decides which atoms the surface is made of: SPEC
// §9) and its PIPSA skin, then the atoms of the surface and their density lattice. dx_path: the
// member's map when o.potential.kind is Dx. Sets t_potential and starts t_vol.
void member_input(MemberDraft& d, const Structure& s, const PairOptions& o, const std::string& dx_path);

// m.pipsa_skin for m.potential (none without one), on surface_structure at o's density spacing:
// for a caller that sets a member's potential itself.
void attach_pipsa_skin(MemberProducts& m, const PairOptions& o);

// Host, once d.m.density holds the density (or d.density has completed: its values are taken
// over here, in t_vol): marching tetrahedra and the regularisation's plan, in t_mesh. An empty
// surface is an InputError naming the structure's file.
void member_surface(MemberDraft& d, const PairOptions& o);

// Host, after the regularisation's iterations on d.regularisation.pos4 (d.regularised): the
// mesh moved, measured and given normals, and (d.residues) its vertices' residues; ends t_mesh.
// d is spent.
MemberProducts member_finish(MemberDraft& d);

}  // namespace surfdiff
