// Residue matching (SPEC §2): pairs the residues of source and target by numbering where it agrees, else by a global sequence alignment per chain pair.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "nodes/structure.hpp"  // for Structure

namespace surfdiff {

struct ResidueMatchingOptions {
  // Numbering "agrees" for a chain pair when at least numbering_overlap of the shorter chain's
  // residues have a (number, insertion code) that occurs in both chains, and at least
  // numbering_agreement of those have the same one-letter code. Otherwise the chains are
  // paired by a sequence alignment. Fractions in [0, 1].
  double numbering_overlap = 0.5;
  double numbering_agreement = 0.8;
  // Sequence alignment: BLOSUM62 scores; a gap of length L costs gap_open + (L - 1) * gap_extend
  // (score units of BLOSUM62, i.e. half bits). Leading and trailing gaps are free when
  // free_end_gaps (chains whose termini were not resolved).
  int gap_open = 10;
  int gap_extend = 1;
  bool free_end_gaps = true;
};

// One residue of a polymer chain (amino acid or nucleotide, standard or modified).
struct PolymerResidue {
  std::string chain;
  int seqid = 0;
  char icode = ' ';
  std::string name;       // residue name as read, e.g. "HIE"
  char code = 'X';        // one-letter code, e.g. 'H'
  std::vector<int> atoms; // indices into Structure::atoms
};

// One-letter code of a residue name ('\0' for waters, ions, ligands): the 20 amino acids,
// force-field variants (HIE, HSD, CYX, ASH, ...), common modified residues (MSE, SEP, ...)
// and nucleotides (DA, A, ...).
char one_letter_code(const std::string& residue_name);

// The polymer residues of a structure in file order, grouped by (chain, number, insertion
// code, name). Waters, ions and ligands are left out.
std::vector<PolymerResidue> polymer_residues(const Structure& s);

// How one chain of the source was paired with one chain of the target.
struct ChainPairing {
  std::string source_chain, target_chain;
  bool by_sequence = false;        // numbering disagreed: sequence alignment used
  int matched = 0;                 // residue pairs
  int identical = 0;               // of which with the same one-letter code
  double numbering_agreement = 0;  // fraction of same-numbered residues with the same code
};

struct ResidueMatch {
  std::vector<PolymerResidue> source, target;
  std::vector<std::pair<int, int>> pairs;  // indices into source, target
  std::vector<ChainPairing> chains;
  bool by_sequence() const;                // any chain pair aligned by sequence
};

// Chains pair by id where both structures have that id, the remaining ones in file order.
ResidueMatch match_residues(const Structure& source, const Structure& target,
                            const ResidueMatchingOptions& options = {});

struct SequenceAlignment {
  std::vector<std::pair<int, int>> pairs;  // aligned positions (index in a, index in b)
  int score = 0;
  int identities = 0;
};

// Global alignment (Needleman–Wunsch with affine gaps, Gotoh) of two one-letter sequences.
SequenceAlignment align_sequences(const std::string& a, const std::string& b,
                                  const ResidueMatchingOptions& options = {});

// BLOSUM62 score of two one-letter codes (letters outside ARNDCQEGHILKMFPSTWYVBZ score as X).
int blosum62(char a, char b);

}  // namespace surfdiff
