#include "graph/ensemble_inputs.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "nodes/error.hpp"
#include "nodes/trajectory.hpp"

namespace fs = std::filesystem;

namespace surfdiff {

namespace {

std::string lower_extension(const fs::path& p) {
  fs::path q = p;
  std::string ext = q.extension().string();
  if (ext == ".gz") ext = q.stem().extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

bool structure_file(const fs::path& p) {
  const std::string e = lower_extension(p);
  return e == ".pdb" || e == ".ent" || e == ".cif" || e == ".mmcif" || e == ".pqr";
}

void add_input(const std::string& input, const EnsembleInputOptions& o, std::vector<Structure>& out, int depth) {
  if (depth > 4) throw InputError(input, "lists nest too deeply");
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input, "no such file or directory");
  if (fs::is_directory(input, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(input))
      if (e.is_regular_file() && structure_file(e.path())) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(input, "the directory holds no PDB, mmCIF or PQR files");
    for (const fs::path& f : files) add_input(f.string(), o, out, depth + 1);
    return;
  }
  const std::string ext = lower_extension(input);
  if (ext == ".txt" || ext == ".list") {
    std::ifstream in(input);
    if (!in) throw InputError(input, "cannot read the list");
    std::string line;
    std::size_t before = out.size();
    while (std::getline(in, line)) {
      const auto first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos || line[first] == '#') continue;
      std::string path = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
      if (fs::path(path).is_relative()) path = (fs::path(input).parent_path() / path).string();
      add_input(path, o, out, depth + 1);
    }
    if (out.size() == before) throw InputError(input, "the list names no structures");
    return;
  }
  if (ext == ".dcd" || ext == ".xtc") {
    if (o.topology.empty()) throw InputError(input, "a trajectory needs --topology TOPOLOGY.pdb");
    std::vector<Structure> frames =
        trajectory_members(o.topology, input, FrameSelection::parse(o.frames, "--frames"), o.structure);
    for (Structure& s : frames) out.push_back(std::move(s));
    return;
  }
  for (Structure& s : read_structures(input, o.structure)) out.push_back(std::move(s));
}

}  // namespace

std::vector<Structure> collect_members(const std::vector<std::string>& inputs, const EnsembleInputOptions& o) {
  std::vector<Structure> out;
  for (const std::string& in : inputs) add_input(in, o, out, 0);
  std::map<std::string, int> count;
  for (Structure& s : out)
    if (int n = ++count[s.label]; n > 1) s.label += "_" + std::to_string(n);
  return out;
}

}  // namespace surfdiff
