// The members of an ensemble from what a user names: files, directories, lists, trajectories.
#pragma once

#include <string>
#include <vector>

#include "nodes/structure.hpp"

namespace surfdiff {

struct EnsembleInputOptions {
  StructureOptions structure;
  std::string topology;       // the topology PDB for .dcd/.xtc inputs
  std::string frames = "::";  // start:stop:step applied to every trajectory
};

// Each input becomes members in order:
// - a directory: its *.pdb, *.ent, *.cif, *.mmcif, *.pqr files (also .gz), sorted by name;
// - a .txt/.list file: one path a line ('#' comments; relative to the list's folder);
// - a .dcd/.xtc trajectory: one member per selected frame (needs topology);
// - any other file: one member per model.
// Labels are made unique by appending "_2", "_3", ... Throws InputError naming the input.
std::vector<Structure> collect_members(const std::vector<std::string>& inputs, const EnsembleInputOptions& o);

}  // namespace surfdiff
