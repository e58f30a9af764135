#include "bench/bench_support.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "nodes/attribute_sampling.hpp"
#include "nodes/coulomb_potential.hpp"
#include "nodes/opendx.hpp"
#include "nodes/structure.hpp"

namespace surfdiff::bench {

double now_ms() {
  using namespace std::chrono;
  return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

Stats Stats::of(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  const std::size_t n = v.size();
  s.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
}

std::string Stats::text(int decimals) const {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.*f-%.*f (%.*f)", decimals, min, decimals, max, decimals, median);
  return buf;
}

nlohmann::json Stats::json() const { return {{"min", min}, {"max", max}, {"median", median}}; }

std::string data_dir() {
  if (const char* env = std::getenv("SURFDIFF_DATA")) return env;
  return SURFDIFF_SHARED_DATA;
}

std::vector<std::string> tim_files() {
  static const char* ids[] = {"1if2", "2v2c", "2v2d", "3pvf", "3qsr", "3qst", "4mkn", "4o4v", "4o4w",
                              "4o50", "4o52", "4o53", "4o54", "4o57", "4pc8", "4rcx", "4y8f"};
  std::vector<std::string> out;
  for (const char* id : ids) out.push_back(data_dir() + "/tim/" + id + ".pdb");
  return out;
}

std::vector<Dataset> benchmark_datasets(std::size_t tim_pairs) {
  const std::string d = data_dir();
  std::vector<Dataset> out;
  out.push_back({"CALB", {d + "/calb/1tca.pdb", d + "/calb/1tca_md_frame2050.pdb"}, {{0, 1}}});
  Dataset tim{"TIM", tim_files(), {}};
  const std::size_t target = 6;  // 4mkn
  // An even sample of the other members onto 4mkn.
  const std::size_t others = tim.files.size() - 1;
  const std::size_t n = std::min(tim_pairs, others);
  for (std::size_t a = 0; a < n; ++a) {
    std::size_t s = a * others / std::max<std::size_t>(n, 1);
    if (s >= target) ++s;
    tim.pairs.push_back({s, target});
  }
  out.push_back(tim);
  out.push_back({"ADK", {d + "/adk/adk_open.pdb", d + "/adk/adk_closed.pdb"}, {{0, 1}}});
  return out;
}

std::shared_ptr<const ScalarAttribute> formal_charge_potential(const Structure& s, float spacing) {
  std::vector<Atom> charged;
  for (const Atom& a : s.atoms) {
    float q = 0;
    if (a.residue == "ASP" && (a.name == "OD1" || a.name == "OD2")) q = -0.5f;
    else if (a.residue == "GLU" && (a.name == "OE1" || a.name == "OE2")) q = -0.5f;
    else if (a.residue == "LYS" && a.name == "NZ") q = 1.0f;
    else if (a.residue == "ARG" && (a.name == "NH1" || a.name == "NH2")) q = 0.5f;
    if (q == 0) continue;
    Atom c = a;
    c.charge = q;
    charged.push_back(c);
  }
  Vec3 lo(1e30f, 1e30f, 1e30f), hi(-1e30f, -1e30f, -1e30f);
  for (const Atom& a : s.atoms) lo = min(lo, a.position), hi = max(hi, a.position);
  const float pad = 12.0f;  // beyond any surface point (σ·cut-off ≪ 12 Å)
  GridMap map;
  map.origin = lo - Vec3(pad, pad, pad);
  map.delta = Vec3(spacing, spacing, spacing);
  map.nx = int(std::ceil((hi.x - lo.x + 2 * pad) / spacing)) + 1;
  map.ny = int(std::ceil((hi.y - lo.y + 2 * pad) / spacing)) + 1;
  map.nz = int(std::ceil((hi.z - lo.z + 2 * pad) / spacing)) + 1;
  std::vector<Vec3> points;
  points.reserve(std::size_t(map.nx) * map.ny * map.nz);
  for (int k = 0; k < map.nz; ++k)
    for (int j = 0; j < map.ny; ++j)
      for (int i = 0; i < map.nx; ++i)
        points.push_back(map.origin + Vec3(i * spacing, j * spacing, k * spacing));
  coulomb_potential(charged, points, map.values);
  return grid_attribute(std::move(map), "formal-charge Coulomb potential");
}

PairOptions benchmark_options(float spacing) {
  PairOptions o;
  o.density.spacing = spacing;
  o.potential.kind = PotentialOptions::Kind::None;  // the attribute is set on the members
  o.validate();
  return o;
}

Structure read_member(const std::string& path) {
  std::vector<Structure> all = read_structures(path, StructureOptions{});
  return std::move(all.front());
}

}  // namespace surfdiff::bench
