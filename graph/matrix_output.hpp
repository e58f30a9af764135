// Ensemble matrices as CSV (one per descriptor, and a symmetrised copy) that pandas reads.
#pragma once

#include <string>
#include <vector>

#include "graph/journal.hpp"

namespace surfdiff {

// M[s][t] for descriptor k; NaN where the pair is missing or failed.
std::vector<std::vector<double>> descriptor_matrix(std::size_t members, const std::vector<PairRecord>& records,
                                                   std::size_t k);

// CSV text: first row ",label_1,...,label_N", then "label_s,v_s1,...": empty cells for NaN,
// values with 9 significant digits.
std::string matrix_csv(const std::vector<std::string>& labels, const std::vector<std::vector<double>>& m);

// (M + Mᵀ)/2 where both are present; the present one where only one is; NaN else.
std::vector<std::vector<double>> symmetrised(const std::vector<std::vector<double>>& m);

// Writes DIR/<name>.csv and DIR/<name>_sym.csv for every descriptor (atomically).
void write_matrices(const std::string& dir, const std::vector<std::string>& labels,
                    const std::vector<PairRecord>& records);

// Reads a matrix CSV written by matrix_csv (labels, values; NaN for empty cells).
void read_matrix_csv(const std::string& path, std::vector<std::string>& labels,
                     std::vector<std::vector<double>>& m);

}  // namespace surfdiff
