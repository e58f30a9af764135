// Trajectories as ensemble members: frame selections, DCD/XTC dispatch, members from a topology.
#include "nodes/trajectory.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include "nodes/dcd.hpp"    // for DcdFile
#include "nodes/error.hpp"  // for InputError
#include "nodes/xtc.hpp"    // for XtcFile

namespace fs = std::filesystem;

namespace surfdiff {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// One DCD or XTC file behind one interface.
class TrajectoryFile {
public:
  explicit TrajectoryFile(const std::string& path) : path_(path) {
    const std::string ext = lower_extension(path);
    if (ext == ".dcd") {
      dcd_ = std::make_unique<DcdFile>(path);
    } else if (ext == ".xtc") {
      xtc_ = std::make_unique<XtcFile>(path);
    } else {
      sniff();
    }
  }

  std::size_t atoms() const { return dcd_ ? dcd_->atoms() : xtc_->atoms(); }
  std::size_t frames() const { return dcd_ ? dcd_->frames() : xtc_->frames(); }
  bool truncated() const { return dcd_ ? dcd_->truncated() : xtc_->truncated(); }
  const std::string& truncation() const { return dcd_ ? dcd_->truncation() : xtc_->truncation(); }
  std::vector<Vec3> read_frame(std::size_t frame) { return dcd_ ? dcd_->read_frame(frame) : xtc_->read_frame(frame); }

  // The selected frame numbers. A selection that reaches the frame where a truncated file
  // ends (an open end, or a stop past the complete frames) is refused, naming that frame.
  std::vector<long> select(const FrameSelection& selection) const {
    const std::size_t complete = frames();
    if (truncated() && (selection.stop < 0 || std::size_t(selection.stop) > complete))
      throw InputError(path_, truncation() + "; select frames before it (a stop of at most " + std::to_string(complete) + ")");
    if (complete == 0) throw InputError(path_, "has no complete frames");
    return selection.resolve(complete, path_);
  }

private:
  // Format from the first bytes: a DCD's first record is "CORD" after a 4- or 8-byte marker,
  // an XTC frame starts with the big-endian magic number 1995.
  void sniff() {
    std::error_code ec;
    if (!fs::exists(path_, ec)) throw InputError(path_, "no such file");
    if (fs::is_directory(path_, ec)) throw InputError(path_, "is a directory, not a trajectory");
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw InputError(path_, std::string("cannot be read: ") + std::strerror(errno));
    unsigned char b[12] = {0};
    in.read(reinterpret_cast<char*>(b), sizeof b);
    const std::size_t got = std::size_t(in.gcount());
    if (got >= 8 && std::memcmp(b + 4, "CORD", 4) == 0) {
      dcd_ = std::make_unique<DcdFile>(path_);
    } else if (got >= 12 && std::memcmp(b + 8, "CORD", 4) == 0) {
      dcd_ = std::make_unique<DcdFile>(path_);
    } else if (got >= 4 && b[0] == 0 && b[1] == 0 && b[2] == 0x07 && b[3] == 0xCB) {  // 1995
      xtc_ = std::make_unique<XtcFile>(path_);
    } else {
      throw InputError(path_, "unknown trajectory format: neither a DCD nor an XTC file (by extension or content)");
    }
  }

  std::string path_;
  std::unique_ptr<DcdFile> dcd_;
  std::unique_ptr<XtcFile> xtc_;
};

// Parses one field of a frame selection: empty gives `fallback`.
long parse_field(const std::string& field, long fallback, const char* what, const std::string& text,
                 const std::string& option) {
  const std::string t = trim(field);
  if (t.empty()) return fallback;
  if (t[0] == '-') throw InputError(option, "'" + text + "': negative " + what + " (frames count from 0; no negative indices)");
  for (char c : t)
    if (!std::isdigit(static_cast<unsigned char>(c)))
      throw InputError(option, "'" + text + "': " + what + " '" + t + "' is not a whole number (expected start:stop:step)");
  errno = 0;
  const long v = std::strtol(t.c_str(), nullptr, 10);
  if (errno == ERANGE) throw InputError(option, "'" + text + "': " + what + " '" + t + "' is too large");
  return v;
}

// Alternate locations in a PDB topology: the trajectory has one position per atom, so each
// atom must have exactly one record (gemmi would drop the B records silently).
void refuse_altlocs(const std::string& topology) {
  const std::string ext = lower_extension(topology);
  if (ext != ".pdb" && ext != ".ent" && ext != ".brk" && ext != ".pdb1") return;
  std::ifstream in(topology, std::ios::binary);
  if (!in) return;  // read_structures reports unreadable files
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.compare(0, 6, "ENDMDL") == 0) break;  // the first model is the topology
    if (line.compare(0, 4, "ATOM") != 0 && line.compare(0, 6, "HETATM") != 0) continue;
    if (line.size() > 16 && line[16] != ' ')
      throw InputError(topology, std::string("alternate location '") + line[16] + "' at line " + std::to_string(number) +
                                     ": a trajectory topology needs exactly one record per atom");
  }
}

// Indices of the topology atoms that `options` keeps (as read_structures selects).
std::vector<std::size_t> kept_atoms(const Structure& topology, const StructureOptions& options, const std::string& where) {
  std::set<std::string> chains;
  {
    std::istringstream in(options.chains);
    std::string item;
    while (std::getline(in, item, ','))
      if (!trim(item).empty()) chains.insert(trim(item));
  }
  std::set<std::string> present;
  for (const Atom& a : topology.atoms) present.insert(a.chain);
  for (const std::string& c : chains)
    if (!present.count(c)) throw InputError(where, "chain '" + c + "' is not in the file");

  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < topology.atoms.size(); ++i) {
    const Atom& a = topology.atoms[i];
    if (!chains.empty() && !chains.count(a.chain)) continue;
    if (is_water_residue(a.residue)) {
      if (!options.keep_waters) continue;
    } else {
      if (a.hetero && !options.keep_hetero) continue;
      if (a.hydrogen && !options.keep_hydrogens) continue;
    }
    kept.push_back(i);
  }
  if (kept.empty())
    throw InputError(where, "the atom selection leaves no atoms of " + std::to_string(topology.atoms.size()));
  return kept;
}

}  // namespace

FrameSelection FrameSelection::parse(const std::string& text, const std::string& option) {
  std::vector<std::string> fields;
  std::size_t begin = 0;
  while (true) {
    const std::size_t colon = text.find(':', begin);
    fields.push_back(text.substr(begin, colon == std::string::npos ? std::string::npos : colon - begin));
    if (colon == std::string::npos) break;
    begin = colon + 1;
  }
  if (fields.size() > 3) throw InputError(option, "'" + text + "': more than three fields (expected start:stop:step)");
  FrameSelection s;
  if (fields.size() == 1) {
    if (trim(fields[0]).empty()) return s;  // everything
    s.start = parse_field(fields[0], 0, "frame", text, option);
    s.stop = s.start + 1;
    return s;
  }
  s.start = parse_field(fields[0], 0, "start", text, option);
  s.stop = parse_field(fields[1], -1, "stop", text, option);
  s.step = parse_field(fields.size() == 3 ? fields[2] : std::string(), 1, "step", text, option);
  if (s.step == 0) throw InputError(option, "'" + text + "': step 0 (must be at least 1)");
  if (s.stop >= 0 && s.stop <= s.start)
    throw InputError(option, "'" + text + "': selects no frames (stop " + std::to_string(s.stop) + " is not after start " +
                                 std::to_string(s.start) + ")");
  return s;
}

std::vector<long> FrameSelection::resolve(std::size_t frames, const std::string& where) const {
  const long n = long(frames);
  const std::string range = n > 0 ? " (the file has " + std::to_string(n) + " frames, 0 to " + std::to_string(n - 1) + ")"
                                  : " (the file has no frames)";
  if (start < 0 || step < 1 || (stop >= 0 && stop <= start))
    throw InputError(where, "frame selection '" + str() + "' is invalid");
  if (start >= n) throw InputError(where, "frame selection '" + str() + "' starts past the last frame" + range);
  if (stop > n) throw InputError(where, "frame selection '" + str() + "' stops past the end" + range);
  const long end = stop < 0 ? n : stop;
  std::vector<long> out;
  for (long f = start; f < end; f += step) out.push_back(f);
  return out;
}

std::string FrameSelection::str() const {
  return (start == 0 ? std::string() : std::to_string(start)) + ":" + (stop < 0 ? std::string() : std::to_string(stop)) +
         (step == 1 ? std::string() : ":" + std::to_string(step));
}

TrajectoryFrames read_trajectory(const std::string& path, const FrameSelection& selection, std::size_t expected_atoms) {
  TrajectoryFile file(path);
  if (expected_atoms > 0 && file.atoms() != expected_atoms)
    throw InputError(path, "has " + std::to_string(file.atoms()) + " atoms per frame, expected " +
                               std::to_string(expected_atoms));
  TrajectoryFrames out;
  out.atoms = file.atoms();
  out.total_frames = file.frames();
  out.truncated = file.truncated();
  out.frame_numbers = file.select(selection);
  out.coordinates.reserve(out.frame_numbers.size());
  for (long f : out.frame_numbers) out.coordinates.push_back(file.read_frame(std::size_t(f)));
  return out;
}

std::vector<Structure> trajectory_members(const std::string& topology, const std::string& trajectory,
                                          const FrameSelection& selection, const StructureOptions& options) {
  refuse_altlocs(topology);
  StructureOptions everything;
  everything.keep_waters = true;
  everything.keep_hetero = true;
  everything.keep_hydrogens = true;
  std::vector<Structure> models = read_structures(topology, everything);
  const Structure& top = models.front();

  TrajectoryFile file(trajectory);
  if (file.atoms() != top.atoms.size())
    throw InputError(trajectory, "has " + std::to_string(file.atoms()) + " atoms per frame, but the topology " + topology +
                                     " has " + std::to_string(top.atoms.size()) +
                                     " (every record counted: waters, hetero groups, hydrogens)");
  const std::vector<std::size_t> kept = kept_atoms(top, options, topology);
  const std::vector<long> frames = file.select(selection);

  const std::string stem = fs::path(trajectory).stem().string();
  std::vector<Structure> members;
  members.reserve(frames.size());
  for (long f : frames) {
    const std::vector<Vec3> xyz = file.read_frame(std::size_t(f));
    Structure s;
    s.path = trajectory;
    s.label = stem + "#" + std::to_string(f);
    s.model = int(f) + 1;
    s.has_charges = top.has_charges;
    s.has_radii = top.has_radii;
    s.atoms.reserve(kept.size());
    for (std::size_t i : kept) {
      s.atoms.push_back(top.atoms[i]);
      s.atoms.back().position = xyz[i];
    }
    members.push_back(std::move(s));
  }
  return members;
}

}  // namespace surfdiff
