#include "graph/matrix_output.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "nodes/atomic_file.hpp"
#include "nodes/error.hpp"

namespace surfdiff {

std::vector<std::vector<double>> descriptor_matrix(std::size_t n, const std::vector<PairRecord>& records,
                                                   std::size_t k) {
  std::vector<std::vector<double>> m(n, std::vector<double>(n, PairRecord::nan));
  for (const PairRecord& r : records)
    if (r.ok && r.source < n && r.target < n) m[r.source][r.target] = r.descriptor(k);
  return m;
}

namespace {
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
}  // namespace

std::string matrix_csv(const std::vector<std::string>& labels, const std::vector<std::vector<double>>& m) {
  std::ostringstream out;
  for (const std::string& l : labels) out << "," << csv_field(l);
  out << "\n";
  char buf[64];
  for (std::size_t s = 0; s < labels.size(); ++s) {
    out << csv_field(labels[s]);
    for (std::size_t t = 0; t < labels.size(); ++t) {
      out << ",";
      if (std::isfinite(m[s][t])) {
        std::snprintf(buf, sizeof buf, "%.9g", m[s][t]);
        out << buf;
      }
    }
    out << "\n";
  }
  return out.str();
}

std::vector<std::vector<double>> symmetrised(const std::vector<std::vector<double>>& m) {
  std::vector<std::vector<double>> s = m;
  for (std::size_t i = 0; i < m.size(); ++i)
    for (std::size_t j = 0; j < m.size(); ++j) {
      const double a = m[i][j], b = m[j][i];
      s[i][j] = std::isfinite(a) && std::isfinite(b) ? 0.5 * (a + b) : (std::isfinite(a) ? a : b);
    }
  return s;
}

void write_matrices(const std::string& dir, const std::vector<std::string>& labels,
                    const std::vector<PairRecord>& records) {
  const auto& names = PairRecord::descriptor_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto m = descriptor_matrix(labels.size(), records, k);
    write_file_atomically(dir + "/" + names[k] + ".csv", matrix_csv(labels, m));
    write_file_atomically(dir + "/" + names[k] + "_sym.csv", matrix_csv(labels, symmetrised(m)));
  }
}

void read_matrix_csv(const std::string& path, std::vector<std::string>& labels,
                     std::vector<std::vector<double>>& m) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open matrix CSV");
  auto split = [](const std::string& line) {
    std::vector<std::string> f;
    std::string cur;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
        else if (c == '"') quoted = false;
        else cur += c;
      } else if (c == '"') quoted = true;
      else if (c == ',') f.push_back(cur), cur.clear();
      else if (c != '\r') cur += c;
    }
    f.push_back(cur);
    return f;
  };
  std::string line;
  if (!std::getline(in, line)) throw InputError(path, "empty matrix CSV");
  std::vector<std::string> head = split(line);
  labels.assign(head.begin() + 1, head.end());
  m.clear();
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<std::string> f = split(line);
    if (f.size() != labels.size() + 1) throw InputError(path, "row '" + f[0] + "' has the wrong number of cells");
    std::vector<double> row;
    for (std::size_t i = 1; i < f.size(); ++i) {
      if (f[i].empty()) { row.push_back(PairRecord::nan); continue; }
      try {
        row.push_back(std::stod(f[i]));
      } catch (const std::exception&) {
        throw InputError(path, "cell '" + f[i] + "' is not a number");
      }
    }
    m.push_back(std::move(row));
  }
  if (m.size() != labels.size()) throw InputError(path, "the matrix is not square");
}

}  // namespace surfdiff
