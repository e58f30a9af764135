// surfdiff.ensemble: the CLI's ensemble graph on a worker thread, the GIL released; Ctrl-C
// interrupts it (the pairs in flight finish, the journal keeps them) and then raises.
#include <chrono>
#include <exception>
#include <future>
#include <map>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <pybind11/stl.h>

#include "apps/options.hpp"
#include "graph/ensemble.hpp"
#include "graph/ensemble_inputs.hpp"
#include "graph/matrix_output.hpp"
#include "python/bindings.hpp"

namespace surfdiff::python {

namespace {

// Paths become members as the CLI's inputs do (directories, lists, trajectories, models);
// Structures are taken as they are. Labels are made unique as collect_members does.
std::vector<Structure> gather_members(const py::list& items, const app::EnsembleCommandOptions& e) {
  EnsembleInputOptions in;
  in.structure = e.options.resolve().structure;
  in.topology = e.topology;
  in.frames = e.frames;
  std::vector<Structure> members;
  for (const py::handle item : items) {
    if (py::isinstance<Structure>(item)) {
      members.push_back(member_structure(item, in.structure, 1, "members"));
    } else {
      const std::string path = py::module_::import("os").attr("fspath")(item).cast<std::string>();
      for (Structure& s : collect_members({path}, in)) members.push_back(std::move(s));
    }
  }
  std::map<std::string, int> seen;
  for (Structure& s : members)
    if (int n = ++seen[s.label]; n > 1) s.label += "_" + std::to_string(n);
  return members;
}

// Runs graph.run on a worker thread; every 50 ms checks for Python signals. A pending
// KeyboardInterrupt interrupts the graph, waits for it, and is raised afterwards.
EnsembleSummary run_interruptibly(EnsembleGraph& graph) {
  Interrupter interrupter;
  std::future<EnsembleSummary> done = std::async(std::launch::async, [&] { return graph.run(&interrupter); });
  bool signalled = false;
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
  {
    py::gil_scoped_release release;
    while (done.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      if (signalled) continue;
      py::gil_scoped_acquire acquire;
      if (PyErr_CheckSignals() != 0) {
        PyErr_Fetch(&type, &value, &trace);
        signalled = true;
        interrupter.interrupt();
      }
    }
  }
  EnsembleSummary s;
  std::exception_ptr failure;
  try {
    s = done.get();  // rethrows the graph's exception
  } catch (...) {
    failure = std::current_exception();
  }
  if (signalled) {  // Ctrl-C wins over a failure it may have caused
    PyErr_Restore(type, value, trace);
    throw py::error_already_set();
  }
  if (failure) std::rethrow_exception(failure);
  return s;
}

py::dict summary_dict(const EnsembleSummary& s) {
  py::dict d;
  d["planned"] = s.planned, d["resumed"] = s.resumed, d["computed"] = s.computed, d["failed"] = s.failed;
  d["interrupted"] = s.interrupted, d["wall_s"] = s.wall_s, d["pairs_per_s"] = s.pairs_per_s;
  d["peak_rss_mb"] = s.peak_rss_mb, d["threads"] = s.threads, d["max_in_flight"] = s.max_in_flight;
  d["device_pairs"] = s.device_pairs;  // per device of the device= list: the pairs it computed
  return d;
}

// ensemble(members, tokens, out_dir, keep_files): labels, one matrix per descriptor, summary.
py::dict ensemble(const py::list& items, const std::vector<std::string>& tokens, const std::string& out_dir,
                  bool keep_files) {
  CLI::App app;
  app::EnsembleCommandOptions e;
  app::add_ensemble_options(app, e);
  app.get_option("inputs")->required(false);
  app.get_option("--output")->required(false);
  parse_tokens(app, tokens);
  std::vector<Structure> members = gather_members(items, e);
  EnsembleOptions o;
  e.configure(members, o);
  if (!keep_files) o.journal_file.clear(), o.write_outputs = false;
  // Several devices as on the command line: device="all" or "0,2" (pairs placed by readiness).
  EnsembleGraph graph(std::move(members), o, out_dir, app::opencl_contexts(e.options.surface.device));
  const EnsembleSummary s = run_interruptibly(graph);

  py::dict out, matrices;
  py::list labels;
  for (const Structure& m : graph.members()) labels.append(m.label);
  const std::vector<std::string>& names = PairRecord::descriptor_names();
  for (std::size_t k = 0; k < names.size(); ++k)
    matrices[py::str(names[k])] = py::cast(descriptor_matrix(graph.members().size(), graph.records(), k));
  out["labels"] = labels;
  out["matrices"] = matrices;
  out["summary"] = summary_dict(s);
  return out;
}

}  // namespace

void bind_ensemble(py::module_& m) {
  m.def("_ensemble", &ensemble, py::arg("members"), py::arg("tokens"), py::arg("out_dir"), py::arg("keep_files"));
}

}  // namespace surfdiff::python
