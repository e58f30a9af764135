// Structure input: PDB, mmCIF (one member per model) and PQR files, read into plain atoms.
#pragma once

#include <string>
#include <vector>

#include "nodes/vec3.hpp"

namespace surfdiff {

struct Atom {
  Vec3 position;           // Å
  float radius = 0;        // Å: the PQR radius when given, else the element's van der Waals radius
  float charge = 0;        // e (PQR only; 0 otherwise)
  std::string name;        // atom name, e.g. "CA" (trimmed)
  std::string element;     // upper case, e.g. "C", "ZN"
  std::string residue;     // residue name, e.g. "ALA"
  std::string chain;       // chain id, may be empty (PQR without chain, segid-only CHARMM files)
  int seqid = 0;           // residue number
  char icode = ' ';        // insertion code
  bool hetero = false;     // HETATM record
  bool hydrogen = false;   // element H or D
};

struct Structure {
  std::string path;        // the file it came from
  std::string label;       // short member label: file stem, plus "#model" for multi-model files
  int model = 0;           // 1-based model number (0 for single-model files)
  bool has_charges = false;  // PQR
  bool has_radii = false;    // PQR
  std::vector<Atom> atoms;
};

struct StructureOptions {
  bool keep_waters = false;     // HOH/WAT/DOD/... dropped by default (SPEC §1)
  bool keep_hetero = true;      // ligands kept by default
  bool keep_hydrogens = true;   // hydrogens are kept here; the density decides whether it uses them
  std::string chains;           // comma-separated chain ids to keep; empty keeps all
};

// Reads a PDB, mmCIF (.cif, .mmcif, optionally .gz) or PQR file. Returns one Structure per
// model. Alternate locations: ' ' or 'A' kept. Throws InputError naming the file for a missing
// or unreadable path, an empty or binary file, a file with no atom records, or a selection
// (chains, waters, hetero) that leaves no atoms.
std::vector<Structure> read_structures(const std::string& path, const StructureOptions& options = {});

// Reads a PQR file (whitespace-separated; chain id optional): charges and radii per atom.
Structure read_pqr(const std::string& path, const StructureOptions& options = {});

// Van der Waals radius of an element (Bondi where defined), Å; 1.8 Å for unknown elements.
float vdw_radius(const std::string& element);

// Element (upper case, "X" if unknown) from an atom name, for records without an element
// column (CHARMM, PQR). atom_name is the raw 4-character PDB name field when available (its
// alignment tells "CA" calcium from " CA" alpha carbon in hetero groups) or the trimmed name.
// Names in standard residues and waters give their first letter (CHARMM "CA", "HT1": C, H).
std::string infer_element(const std::string& atom_name, const std::string& residue);

// Water residue names (HOH, WAT, DOD, TIP3, SOL, ...), case-insensitive.
bool is_water_residue(const std::string& residue);

}  // namespace surfdiff
