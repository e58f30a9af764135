// The ensemble journal: one JSON line per finished pair, flushed at once, read back by --resume.
#pragma once

#include <cstdio>
#include <iosfwd>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "nodes/descriptors.hpp"

namespace surfdiff {

// The global descriptors an ensemble keeps per pair (one matrix each).
struct PairRecord {
  std::size_t source = 0, target = 0;  // member indices
  bool ok = false;
  std::string error;                    // when !ok
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  // One value per descriptor_names() entry (nodes/descriptor_table.hpp's matrix descriptors);
  // NaN where missing.
  std::vector<double> values = std::vector<double>(descriptor_names().size(), nan);
  double t_sum = 0;           // ms, the pair's own phases (members' products excluded)
  std::size_t vertices = 0;   // mapped vertices after refinement
  int device = -1;            // index of the device (of the run's --device list) it ran on
  std::string device_errors;  // devices that failed this pair before it ran on `device` (moved)

  static const std::vector<std::string>& descriptor_names();  // matrix_descriptor_names()
  double descriptor(std::size_t k) const { return values[k]; }
  double descriptor(const std::string& name) const;  // InputError for an unknown name
  void set(const std::string& name, double v);       // InputError for an unknown name
  // Every matrix descriptor of a finished pair, read through the descriptor table.
  void set_descriptors(const GlobalDescriptors& d);
};

nlohmann::json to_json(const PairRecord& r);
// A member line ({"member": i, ...}: what a member's preparation reported, e.g. pdb2pqr's
// changes), written beside the pair lines; readers of pair lines skip it.
bool is_member_line(const nlohmann::json& j);
PairRecord pair_record_from_json(const nlohmann::json& j);

// A journal's first line parsed: an object with "surfdiff_journal", "members" (an array) and
// "parameters", else InputError(path, "the first line is not a surfdiff journal header"). The
// one reader of the header (resume, merge and the viewer's pair recomputation use it).
nlohmann::json parse_journal_header(const std::string& line, const std::string& path);

class Journal {
public:
  // Opens path for appending. With resume, an existing journal must have the same header
  // (members, parameters and descriptors) or InputError(path, ...) is thrown; without resume
  // the file is started anew. The header line is written when the file is new, with
  // "descriptors": the names its records hold (a journal without them holds the eight of
  // surfdiff_journal 1 before SI/ED, and cannot be resumed by this version).
  Journal(const std::string& path, const nlohmann::json& header, bool resume);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  // The pairs already recorded (resume), in file order; a torn last line is ignored.
  const std::vector<PairRecord>& recorded() const { return recorded_; }
  // Appends one line and flushes it to the OS (fsync every line: a finished pair survives a
  // SIGKILL and a power cut alike). Thread-safe. A failed write, flush or fsync throws
  // InputError(path, "cannot write|fsync the journal (<strerror>)"), as the header's does.
  void append(const PairRecord& r);
  // Appends a member line (is_member_line), once per member and journal.
  void append_member(std::size_t member, const nlohmann::json& record);

private:
  void read_records(std::istream& in);
  void rewrite(const nlohmann::json& header);
  void write_line(const std::string& line);  // under mutex_ (or in the constructor)

  std::string path_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
  std::vector<PairRecord> recorded_;
  std::vector<nlohmann::json> member_lines_;  // kept across a resume
  std::vector<bool> member_written_;
};

}  // namespace surfdiff
