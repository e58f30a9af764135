#include "graph/pair_chain.hpp"

#include <cstdio>

#include "graph/clock.hpp"
#include "graph/pair_stages.hpp"
#include "nodes/error.hpp"
#include "nodes/pair_lattice.hpp"

namespace surfdiff {

PotentialOptions parse_potential(const std::string& spec) {
  PotentialOptions p;
  if (spec == "auto") p.kind = PotentialOptions::Kind::Auto;
  else if (spec == "none") p.kind = PotentialOptions::Kind::None;
  else if (spec == "coulomb") p.kind = PotentialOptions::Kind::Coulomb;
  else if (spec == "apbs") p.kind = PotentialOptions::Kind::Apbs;
  else if (spec.rfind("dx:", 0) == 0) {
    p.kind = PotentialOptions::Kind::Dx;
    const std::string rest = spec.substr(3);
    const std::size_t comma = rest.find(',');
    if (comma == std::string::npos || comma == 0 || comma + 1 == rest.size())
      throw InputError("--potential", "expected dx:SOURCE.dx,TARGET.dx (got '" + spec + "')");
    p.dx_source = rest.substr(0, comma);
    p.dx_target = rest.substr(comma + 1);
  } else {
    throw InputError("--potential", "expected auto, none, coulomb, apbs or dx:S.dx,T.dx (got '" + spec + "')");
  }
  return p;
}

const char* to_string(PotentialOptions::Kind k) {
  switch (k) {
    case PotentialOptions::Kind::Auto: return "auto";
    case PotentialOptions::Kind::None: return "none";
    case PotentialOptions::Kind::Dx: return "dx";
    case PotentialOptions::Kind::Coulomb: return "coulomb";
    case PotentialOptions::Kind::Apbs: return "apbs";
  }
  return "?";
}

void PairOptions::validate() const {
  density.validate();
  regularisation.validate();
  gvf.validate();
  mapping.validate();
  if (refinement.max_level < 0) throw InputError("--refine-levels", "must be ≥ 0");
  if (!(refinement.max_edge > 0)) throw InputError("--refine-edge", "must be > 0");
  if (!(potential.offset >= 0 && potential.offset <= 10))
    throw InputError("--potential-offset", "must lie in [0, 10] Å");
  if (!(potential.outlier_bound > 0)) throw InputError("--phi-bound", "must be > 0 kT/e");
  if (!(unmapped.tolerance >= 0 && unmapped.tolerance < 1))
    throw InputError("--unmapped-tolerance", "must lie in [0, 1)");
}

PairResult compare_pair(const MemberProducts& S, const MemberProducts& T, const PairOptions& o,
                        const ocl::Context* ctx, bool include_member_times) {
  const PairAlignment a = align_stage(S, T, o);
  const PairGeometry g = lattice_stage(S, T, a, o);
  const PairField f = gvf_stage(g, o, ctx);
  const PairMapping m = refine_stage(map_stage(S, a, g, f, o, ctx), g, f, o, ctx);
  return measure_stage(S, T, a, g, f, m, o, include_member_times);
}

std::string potential_warning(const PairResult& r) {
  const PotentialOutliers& x = r.outliers;
  if (x.count() == 0) return "";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "warning: %s -> %s: %zu source and %zu target vertices sample |phi| > %.0f kT/e (worst %.1f kT/e, "
                "nearest atom %s): a sample next to a charge; see --potential-offset",
                r.source_label.c_str(), r.target_label.c_str(), x.source, x.target, double(x.bound),
                double(x.worst_value), r.worst_atom.c_str());
  return buf;
}

}  // namespace surfdiff
