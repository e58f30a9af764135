#include "graph/journal.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>

#include <nlohmann/json.hpp>

#include "nodes/descriptor_table.hpp"
#include "nodes/error.hpp"

namespace surfdiff {

using nlohmann::json;

const std::vector<std::string>& PairRecord::descriptor_names() { return matrix_descriptor_names(); }

namespace {
std::size_t descriptor_index(const std::string& name) {
  const auto& names = PairRecord::descriptor_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw InputError("descriptor", "no matrix descriptor named '" + name + "'");
  return std::size_t(it - names.begin());
}
}  // namespace

double PairRecord::descriptor(const std::string& name) const { return values[descriptor_index(name)]; }
void PairRecord::set(const std::string& name, double v) { values[descriptor_index(name)] = v; }

void PairRecord::set_descriptors(const GlobalDescriptors& d) {
  for (const std::string& name : descriptor_names()) set(name, descriptor_value(*find_descriptor(name), d));
}

namespace {
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double num(const json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : PairRecord::nan;
}
}  // namespace

json to_json(const PairRecord& r) {
  json j = {{"source", r.source}, {"target", r.target}, {"ok", r.ok}};
  if (!r.ok) j["error"] = r.error;
  const auto& names = PairRecord::descriptor_names();
  for (std::size_t k = 0; k < names.size(); ++k) j[names[k]] = num(r.descriptor(k));
  j["t_sum"] = r.t_sum;
  j["vertices"] = r.vertices;
  if (r.device >= 0) j["device"] = r.device;
  if (!r.device_errors.empty()) j["device_errors"] = r.device_errors;
  return j;
}

bool is_member_line(const json& j) { return j.is_object() && j.contains("member"); }

PairRecord pair_record_from_json(const json& j) {
  PairRecord r;
  r.source = j.at("source").get<std::size_t>();
  r.target = j.at("target").get<std::size_t>();
  r.ok = j.at("ok").get<bool>();
  if (j.contains("error")) r.error = j["error"].get<std::string>();
  const auto& names = PairRecord::descriptor_names();
  for (std::size_t k = 0; k < names.size(); ++k) r.values[k] = num(j, names[k].c_str());
  r.t_sum = num(j, "t_sum");
  if (j.contains("vertices")) r.vertices = j["vertices"].get<std::size_t>();
  if (j.contains("device")) r.device = j["device"].get<int>();
  if (j.contains("device_errors")) r.device_errors = j["device_errors"].get<std::string>();
  return r;
}

namespace {

// "members[3].path" from the JSON pointer "/3/path" under `root` ("members"; "" for none); an
// element appended to an array ("/-") is "[+]".
std::string field_name(const std::string& root, const std::string& pointer) {
  std::string out = root;
  std::size_t pos = 1;
  while (pos <= pointer.size() && !pointer.empty()) {
    const std::size_t end = std::min(pointer.find('/', pos), pointer.size());
    const std::string token = pointer.substr(pos, end - pos);
    const bool index = token == "-" || (!token.empty() && token.find_first_not_of("0123456789") == std::string::npos);
    out += index ? "[" + (token == "-" ? std::string("+") : token) + "]" : (out.empty() ? "" : ".") + token;
    pos = end + 1;
  }
  return out;
}

// What differs between the journal's header part `was` and this run's `now`, old value -> new:
// "density.spacing 1.5 -> 1.0; pairs \"all\" -> \"upper\"" (at most 8, then how many more).
std::string differences(const std::string& root, const json& was, const json& now) {
  const json patch = json::diff(was, now);
  std::string out;
  for (std::size_t k = 0; k < patch.size(); ++k) {
    if (k == 8) return out + "; and " + std::to_string(patch.size() - k) + " more";
    const std::string pointer = patch[k].at("path").get<std::string>();
    const std::string op = patch[k].at("op").get<std::string>();
    const std::string before = op == "add" ? "(none)" : was.at(json::json_pointer(pointer)).dump();
    const std::string after = op == "remove" ? "(none)" : patch[k].at("value").dump();
    out += (k ? "; " : "") + field_name(root, pointer) + " " + before + " -> " + after;
  }
  return out;
}

// The descriptors a journal header says its records hold; surfdiff_journal 1 before the table
// had no list and held these eight.
json journal_descriptors(const json& h) {
  if (h.contains("descriptors")) return h["descriptors"];
  return json{"D_phi", "D_sign", "G", "D_phi_all", "D_sign_all", "G_all", "unmapped_fraction", "RMSD"};
}

// Throws InputError(path, ...) naming what differs unless the journal's header `was` has this
// run's members, parameters and descriptors.
void check_resumable(const std::string& path, const json& was, const json& now) {
  if (was.at("members") != now.at("members"))
    throw InputError(path, "the journal was written for other members (" +
                               differences("members", was.at("members"), now.at("members")) + "); cannot resume");
  if (was.at("parameters") != now.at("parameters"))
    throw InputError(path, "the journal was written with other parameters (" +
                               differences("", was.at("parameters"), now.at("parameters")) + "); cannot resume");
  if (journal_descriptors(was) != now.at("descriptors"))
    throw InputError(path, "the journal was written by a surfdiff with other descriptors (" +
                               journal_descriptors(was).dump() + ", this one keeps " + now.at("descriptors").dump() +
                               "); cannot resume, start anew without --resume");
}

// "cannot <what> the journal (<errno text>)", and "disk full" when it is.
InputError journal_error(const std::string& path, const std::string& what, int error) {
  return InputError(path, "cannot " + what + " the journal (" + std::strerror(error) +
                              (error == ENOSPC ? ": disk full" : "") + ")");
}

}  // namespace

json parse_journal_header(const std::string& line, const std::string& path) {
  json h;
  try {
    h = json::parse(line);
  } catch (const std::exception&) {
    throw InputError(path, "the first line is not a surfdiff journal header");
  }
  if (!h.is_object() || !h.contains("surfdiff_journal") || !h.contains("members") || !h["members"].is_array() ||
      !h.contains("parameters"))
    throw InputError(path, "the first line is not a surfdiff journal header");
  return h;
}

// Reads the records and member lines after the header; a line torn by a kill in mid-write is
// left out (that pair is simply not finished).
void Journal::read_records(std::istream& in) {
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      json j = json::parse(line);
      if (is_member_line(j)) {
        const std::size_t i = j["member"].get<std::size_t>();
        if (i >= member_written_.size()) member_written_.resize(i + 1, false);
        if (!member_written_[i]) member_lines_.push_back(std::move(j));
        member_written_[i] = true;
      } else {
        recorded_.push_back(pair_record_from_json(j));
      }
    } catch (const std::exception&) {
    }
  }
}

// Drops a torn tail so the next line starts cleanly: the good lines written anew.
void Journal::rewrite(const json& header) {
  std::ofstream out(path_ + ".tmp", std::ios::trunc);
  out << header.dump() << "\n";
  for (const json& m : member_lines_) out << m.dump() << "\n";
  for (const PairRecord& r : recorded_) out << to_json(r).dump() << "\n";
  out.close();
  if (!out || std::rename((path_ + ".tmp").c_str(), path_.c_str()) != 0)
    throw InputError(path_, "cannot rewrite the journal");
}

Journal::Journal(const std::string& path, const json& header_in, bool resume) : path_(path) {
  json header = header_in;
  header["descriptors"] = PairRecord::descriptor_names();
  bool fresh = true;
  if (resume) {
    std::ifstream in(path);
    std::string line;
    if (in && std::getline(in, line)) {
      check_resumable(path, parse_journal_header(line, path), header);
      fresh = false;
      read_records(in);
    }
  }
  if (!fresh) rewrite(header);
  file_ = std::fopen(path.c_str(), fresh ? "w" : "a");
  if (!file_) throw journal_error(path, "open", errno);
  if (fresh) write_line(header.dump() + "\n");
}

Journal::~Journal() {
  if (file_) std::fclose(file_);
}

void Journal::write_line(const std::string& line) {
  errno = 0;
  if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
    throw journal_error(path_, "write", errno ? errno : EIO);
  if (::fsync(::fileno(file_)) != 0) throw journal_error(path_, "fsync", errno);
}

void Journal::append(const PairRecord& r) {
  const std::string line = to_json(r).dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  write_line(line);
}

void Journal::append_member(std::size_t member, const json& record) {
  json j = record;
  j["member"] = member;
  const std::string line = j.dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  if (member < member_written_.size() && member_written_[member]) return;
  if (member >= member_written_.size()) member_written_.resize(member + 1, false);
  write_line(line);
  member_written_[member] = true;
}

}  // namespace surfdiff
