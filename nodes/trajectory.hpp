// MD trajectories as ensemble members: frame selection, frames of a DCD/XTC file, one member per frame.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "nodes/structure.hpp"  // for Structure, StructureOptions
#include "nodes/vec3.hpp"       // for Vec3

namespace surfdiff {

// Which frames to use: 0-based start, exclusive stop, step, as in Python's slices (no negative
// numbers). stop = -1 means "to the end of the file".
struct FrameSelection {
  long start = 0;
  long stop = -1;  // exclusive; -1: the end
  long step = 1;   // ≥ 1

  // "start:stop:step" with Python-like omissions ("::7", "10:", ":50", "" = all), or one frame
  // number ("12" = frame 12 only). Throws InputError(option, ...) for anything else: not
  // integers, negative numbers, step 0, more than three fields, stop ≤ start.
  static FrameSelection parse(const std::string& text, const std::string& option = "--frames");

  // The selected frame numbers of a trajectory with `frames` frames. Throws
  // InputError(where, ...) when start is at or past the end, an explicit stop lies past the
  // end, or nothing is selected.
  std::vector<long> resolve(std::size_t frames, const std::string& where) const;

  // The selection as parse() reads it, with Python's omissions: "200:", ":50", "::7", "3:40:6".
  std::string str() const;
};

struct TrajectoryFrames {
  std::size_t atoms = 0;                       // atoms per frame
  std::size_t total_frames = 0;                // complete frames in the file
  bool truncated = false;                      // the file ends inside frame total_frames (none selected)
  std::vector<long> frame_numbers;             // 0-based, one per selected frame
  std::vector<std::vector<Vec3>> coordinates;  // Å, one vector of `atoms` positions per selected frame
};

// Reads the selected frames of a DCD (CHARMM/NAMD) or XTC (GROMACS) file, chosen by extension
// (.dcd, .xtc) or else by the file's first bytes; only the selected frames are read. Throws
// InputError(path, ...) for an unreadable or unrecognised file, a selected frame that is
// truncated (also when the selection runs to the end of a file that ends inside a frame: its
// message names that frame and the complete frames before it), a damaged frame, a selection
// beyond the end, or an atom count other than expected_atoms (when > 0).
TrajectoryFrames read_trajectory(const std::string& path, const FrameSelection& selection,
                                 std::size_t expected_atoms = 0);

// One Structure per selected frame. The topology (PDB, mmCIF or PQR; its first model) is read
// with every atom kept (waters, hetero groups, hydrogens) so that its atoms are the trajectory's,
// in order; the frame's coordinates replace the topology's; then `options` selects atoms as
// read_structures() would (waters dropped by default, chains, hetero, hydrogens). Labels are
// "<trajectory stem>#<frame>" (0-based frame), path is the trajectory, model is frame + 1.
// Throws InputError naming both files when their atom counts differ, InputError(topology, ...)
// for alternate locations in a PDB topology (one record per atom is needed) or a selection
// that leaves no atoms, and read_trajectory()'s errors.
std::vector<Structure> trajectory_members(const std::string& topology, const std::string& trajectory,
                                          const FrameSelection& selection, const StructureOptions& options = {});

}  // namespace surfdiff
