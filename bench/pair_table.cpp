#include "bench/pair_table.hpp"

#include <cstdio>
#include <map>

#include "graph/member_chain.hpp"
#include "opencl/context.hpp"

namespace surfdiff::bench {

nlohmann::json PairTableRow::json() const {
  return {{"dataset", dataset},     {"spacing", spacing},       {"members", members},
          {"pairs", pairs},         {"voxels", voxels.json()},  {"vertices", vertices.json()},
          {"t_vol", t_vol.json()},  {"t_mesh", t_mesh.json()},  {"t_gvf", t_gvf.json()},
          {"t_map", t_map.json()},  {"t_sub", t_sub.json()},    {"t_back", t_back.json()},
          {"t_meas", t_meas.json()}, {"t_sum", t_sum.json()},   {"cached_pair", cached_pair.json()},
          {"cold_seven", cold_seven.json()}, {"D_phi", D_phi}, {"D_sign", D_sign}, {"G", G}};
}

namespace {

MemberProducts prepare(const Structure& s, const std::shared_ptr<const ScalarAttribute>& phi,
                       const PairOptions& o, const ocl::Context* ctx) {
  MemberProducts m = prepare_member(s, o, "", ctx);
  m.potential = phi;
  attach_pipsa_skin(m, o);  // as a member of an ensemble keeps it
  return m;
}

}  // namespace

PairTableRow run_pair_table(const Dataset& d, float spacing, const PairTableOptions& opt,
                            const ocl::Context* ctx) {
  const PairOptions o = benchmark_options(spacing);
  // Reading the inputs and their potentials is outside the timed region (as in the paper).
  std::map<std::size_t, Structure> structures;
  std::map<std::size_t, std::shared_ptr<const ScalarAttribute>> phi;
  for (const auto& [s, t] : d.pairs)
    for (std::size_t m : {s, t})
      if (!structures.count(m)) {
        structures[m] = read_member(d.files[m]);
        phi[m] = formal_charge_potential(structures[m]);
      }

  PairTableRow row;
  row.dataset = d.name;
  row.spacing = spacing;
  row.members = structures.size();
  row.pairs = d.pairs.size();
  std::vector<double> vox, verts, tv, tm, tg, tmap, ts, tb, tme, tsum, cached;
  bool warmed = false;
  for (const auto& [si, ti] : d.pairs) {
    const Structure& S = structures[si];
    const Structure& T = structures[ti];
    if (!warmed) {  // kernels built and the allocator warm before the first counted run
      const MemberProducts ms = prepare(S, phi[si], o, ctx), mt = prepare(T, phi[ti], o, ctx);
      const PairResult r = compare_pair(ms, mt, o, ctx, true);
      row.D_phi = r.global.D_phi, row.D_sign = r.global.D_sign, row.G = r.global.G;
      warmed = true;
    }
    for (int rep = 0; rep < opt.repeats; ++rep) {
      const MemberProducts ms = prepare(S, phi[si], o, ctx), mt = prepare(T, phi[ti], o, ctx);
      const PairResult r = compare_pair(ms, mt, o, ctx, true);
      const PairTimes& t = r.times;
      vox.push_back(double(r.lattice.voxels()));
      verts.push_back(double(r.source_vertices));
      tv.push_back(t.t_vol), tm.push_back(t.t_mesh), tg.push_back(t.t_gvf), tmap.push_back(t.t_map);
      ts.push_back(t.t_sub), tb.push_back(t.t_back), tme.push_back(t.t_meas), tsum.push_back(t.sum());
    }
    const MemberProducts ms = prepare(S, phi[si], o, ctx), mt = prepare(T, phi[ti], o, ctx);
    for (int rep = 0; rep < opt.repeats; ++rep) {
      const PairResult r = compare_pair(ms, mt, o, ctx, false);
      const PairTimes& t = r.times;
      cached.push_back(t.t_gvf + t.t_map + t.t_sub + t.t_back + t.t_meas);
    }
  }
  row.voxels = Stats::of(vox), row.vertices = Stats::of(verts);
  row.t_vol = Stats::of(tv), row.t_mesh = Stats::of(tm), row.t_gvf = Stats::of(tg);
  row.t_map = Stats::of(tmap), row.t_sub = Stats::of(ts), row.t_back = Stats::of(tb);
  row.t_meas = Stats::of(tme), row.t_sum = Stats::of(tsum);
  row.cold_seven = row.t_sum;
  row.cached_pair = Stats::of(cached);
  return row;
}

void print_pair_table(const std::vector<PairTableRow>& rows) {
  std::printf("\nTable 1 (ms; min-max (median) over pairs x repeats; cold: member products recomputed)\n");
  std::printf("%-6s %5s %4s %8s %7s  %-16s %-16s %-16s %-16s %-12s %-14s %-12s %-18s | %-14s\n", "data",
              "dx", "#Dat", "#Vox", "#V", "t_vol", "t_mesh", "t_gvf", "t_map", "t_sub", "t_back",
              "t_meas", "t_sum", "cached 5 phases");
  for (const PairTableRow& r : rows)
    std::printf("%-6s %5.2f %4zu %7.0fk %6.1fk  %-16s %-16s %-16s %-16s %-12s %-14s %-12s %-18s | %-14s\n",
                r.dataset.c_str(), r.spacing, r.members, r.voxels.median / 1e3, r.vertices.median / 1e3,
                r.t_vol.text().c_str(), r.t_mesh.text().c_str(), r.t_gvf.text().c_str(),
                r.t_map.text().c_str(), r.t_sub.text().c_str(), r.t_back.text().c_str(),
                r.t_meas.text().c_str(), r.t_sum.text().c_str(), r.cached_pair.text().c_str());
  std::printf("paper (GTX 760, SPEC §12): t_mesh includes t_vol; t_sub includes backtracking\n");
  std::printf("P450   24 617k 67k  t_mesh 40-67 (53)  t_gvf 50-81 (62)  t_map 3-45 (24)  t_sub 50-1545 (407)  t_meas 29-48 (33)  sum 121-1705 (516)\n");
  std::printf("TIM    26 402k 41k  t_mesh 29-62 (35)  t_gvf 34-62 (41)  t_map 2-26 (17)  t_sub 47-197 (128)   t_meas 28-43 (30)  sum 106-328 (211)\n");
  std::printf("CALB  152 435k 48k  t_mesh 37-79 (51)  t_gvf 35-63 (42)  t_map 2-125 (18) t_sub 42-285 (158)   t_meas 28-44 (33)  sum 108-596 (260)\n");
}

}  // namespace surfdiff::bench
