#include "graph/viewer_node.hpp"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "graph/pair_chain.hpp"
#include "graph/pair_graph.hpp"
#include "graph/pair_output.hpp"
#include "nodes/error.hpp"
#include "opencl/context.hpp"

namespace surfdiff {

using nlohmann::json;
namespace fs = std::filesystem;

std::shared_ptr<render::LiveMatrix> make_live_matrix(const std::vector<Structure>& members) {
  std::vector<std::string> labels;
  for (const Structure& s : members) labels.push_back(s.label);
  return std::make_shared<render::LiveMatrix>(labels, PairRecord::descriptor_names());
}

std::unique_ptr<ViewerNode> make_viewer_node(tbb::flow::graph& g, std::shared_ptr<render::LiveMatrix> live) {
  if (!live) throw std::invalid_argument("viewer node: no live matrix");
  return std::make_unique<ViewerNode>(g, tbb::flow::unlimited, [live](const PairRecord& r) {
    if (r.source < live->size() && r.target < live->size()) {
      std::vector<double> values(PairRecord::descriptor_names().size(), PairRecord::nan);
      if (r.ok)
        for (std::size_t k = 0; k < values.size(); ++k) values[k] = r.descriptor(k);
      live->set(r.source, r.target, values);
      live->set_status(std::to_string(live->filled()) + " pairs finished");
    }
    return tbb::flow::continue_msg();
  });
}

namespace {

struct EnsembleMember {
  std::string path, label;
  int model = 0;
};

// Members and parameters of the ensemble in dir: the journal header, else summary.json.
void read_ensemble(const std::string& dir, std::vector<EnsembleMember>& members, json& parameters) {
  const std::string journal = dir + "/journal.jsonl", summary = dir + "/summary.json";
  std::ifstream in(journal);
  std::string line;
  if (in && std::getline(in, line)) {
    const json h = parse_journal_header(line, journal);
    for (const json& m : h.at("members"))
      members.push_back({m.value("path", std::string()), m.value("label", std::string()), m.value("model", 0)});
    parameters = h.at("parameters");
    return;
  }
  std::ifstream sin(summary);
  if (!sin) throw InputError(dir, "holds neither journal.jsonl nor summary.json: cannot compute pairs");
  json s;
  try {
    s = json::parse(sin);
  } catch (const std::exception&) {
    throw InputError(summary, "not valid JSON");
  }
  if (!s.contains("paths") || !s["paths"].is_array() || !s.contains("parameters"))
    throw InputError(summary, "has no paths or parameters");
  const json labels = s.value("members", json::array());
  for (std::size_t k = 0; k < s["paths"].size(); ++k)
    members.push_back({s["paths"][k].get<std::string>(),
                       k < labels.size() ? labels[k].get<std::string>() : std::string(), 0});
  parameters = s["parameters"];
}

Structure reread_member(const EnsembleMember& m, const StructureOptions& o) {
  std::vector<Structure> models = read_structures(m.path, o);
  for (Structure& s : models)
    if (s.model == m.model || (m.model == 0 && models.size() == 1)) {
      if (!m.label.empty()) s.label = m.label;
      return std::move(s);
    }
  throw InputError(m.path, "model " + std::to_string(m.model) + " not found (trajectory frames cannot be re-read)");
}

}  // namespace

std::string compute_ensemble_pair(const std::string& dir, std::size_t i, std::size_t j, const ocl::Context* ctx) {
  std::vector<EnsembleMember> members;
  json parameters;
  read_ensemble(dir, members, parameters);
  if (i >= members.size() || j >= members.size())
    throw InputError(dir, "no pair " + std::to_string(i) + "," + std::to_string(j) + " among " +
                              std::to_string(members.size()) + " members");
  if (parameters.value("custom_attribute", false))
    throw InputError(dir, "the ensemble compared a custom attribute; its pairs cannot be recomputed here");
  const PairOptions o = pair_options_from_json(parameters, dir + "/summary.json parameters");
  o.validate();
  if (!ctx) throw InputError(dir, "computing a pair on demand needs an OpenCL device");
  // The pair's two members (one when i == j) on a stage graph of the call's own.
  std::vector<Structure> pair_members{reread_member(members[i], o.structure)};
  if (i != j) pair_members.push_back(reread_member(members[j], o.structure));
  const PairResult r = compare_on_stage_graph(std::move(pair_members), {0, i == j ? 0u : 1u}, o, ctx->fork());
  const std::string out = (fs::path(dir) / "pairs" / (std::to_string(i) + "_" + std::to_string(j))).string();
  write_pair_outputs(out, r, o, ctx->device().name);
  return out;
}

}  // namespace surfdiff
