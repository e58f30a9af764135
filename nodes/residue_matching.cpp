// Residue matching by numbering or by Needleman–Wunsch (Gotoh) sequence alignment, BLOSUM62.
#include "nodes/residue_matching.hpp"

#include <algorithm>
#include <cctype>
#include <climits>
#include <cstdint>
#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

namespace surfdiff {
namespace {

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// BLOSUM62 (Henikoff & Henikoff 1992), rows and columns in this order.
constexpr char kBlosumOrder[] = "ARNDCQEGHILKMFPSTWYVBZX";
constexpr signed char kBlosum62[23][23] = {
    // A   R   N   D   C   Q   E   G   H   I   L   K   M   F   P   S   T   W   Y   V   B   Z   X
    {4, -1, -2, -2, 0, -1, -1, 0, -2, -1, -1, -1, -1, -2, -1, 1, 0, -3, -2, 0, -2, -1, 0},          // A
    {-1, 5, 0, -2, -3, 1, 0, -2, 0, -3, -2, 2, -1, -3, -2, -1, -1, -3, -2, -3, -1, 0, -1},          // R
    {-2, 0, 6, 1, -3, 0, 0, 0, 1, -3, -3, 0, -2, -3, -2, 1, 0, -4, -2, -3, 3, 0, -1},               // N
    {-2, -2, 1, 6, -3, 0, 2, -1, -1, -3, -4, -1, -3, -3, -1, 0, -1, -4, -3, -3, 4, 1, -1},          // D
    {0, -3, -3, -3, 9, -3, -4, -3, -3, -1, -1, -3, -1, -2, -3, -1, -1, -2, -2, -1, -3, -3, -2},     // C
    {-1, 1, 0, 0, -3, 5, 2, -2, 0, -3, -2, 1, 0, -3, -1, 0, -1, -2, -1, -2, 0, 3, -1},              // Q
    {-1, 0, 0, 2, -4, 2, 5, -2, 0, -3, -3, 1, -2, -3, -1, 0, -1, -3, -2, -2, 1, 4, -1},             // E
    {0, -2, 0, -1, -3, -2, -2, 6, -2, -4, -4, -2, -3, -3, -2, 0, -2, -2, -3, -3, -1, -2, -1},       // G
    {-2, 0, 1, -1, -3, 0, 0, -2, 8, -3, -3, -1, -2, -1, -2, -1, -2, -2, 2, -3, 0, 0, -1},           // H
    {-1, -3, -3, -3, -1, -3, -3, -4, -3, 4, 2, -3, 1, 0, -3, -2, -1, -3, -1, 3, -3, -3, -1},        // I
    {-1, -2, -3, -4, -1, -2, -3, -4, -3, 2, 4, -2, 2, 0, -3, -2, -1, -2, -1, 1, -4, -3, -1},        // L
    {-1, 2, 0, -1, -3, 1, 1, -2, -1, -3, -2, 5, -1, -3, -1, 0, -1, -3, -2, -2, 0, 1, -1},           // K
    {-1, -1, -2, -3, -1, 0, -2, -3, -2, 1, 2, -1, 5, 0, -2, -1, -1, -1, -1, 1, -3, -1, -1},         // M
    {-2, -3, -3, -3, -2, -3, -3, -3, -1, 0, 0, -3, 0, 6, -4, -2, -2, 1, 3, -1, -3, -3, -1},         // F
    {-1, -2, -2, -1, -3, -1, -1, -2, -2, -3, -3, -1, -2, -4, 7, -1, -1, -4, -3, -2, -2, -1, -2},    // P
    {1, -1, 1, 0, -1, 0, 0, 0, -1, -2, -2, 0, -1, -2, -1, 4, 1, -3, -2, -2, 0, 0, 0},               // S
    {0, -1, 0, -1, -1, -1, -1, -2, -2, -1, -1, -1, -1, -2, -1, 1, 5, -2, -2, 0, -1, -1, 0},         // T
    {-3, -3, -4, -4, -2, -2, -3, -2, -2, -3, -2, -3, -1, 1, -4, -3, -2, 11, 2, -3, -4, -3, -2},     // W
    {-2, -2, -2, -3, -2, -1, -2, -3, 2, -1, -1, -2, -1, 3, -3, -2, -2, 2, 7, -1, -3, -2, -1},       // Y
    {0, -3, -3, -3, -1, -2, -2, -3, -3, 3, 1, -2, 1, -1, -2, -2, 0, -3, -1, 4, -3, -2, -1},         // V
    {-2, -1, 3, 4, -3, 0, 1, -1, 0, -3, -4, 0, -3, -3, -2, 0, -1, -4, -3, -3, 4, 1, -1},            // B
    {-1, 0, 0, 1, -3, 3, 4, -2, 0, -3, -3, 1, -1, -3, -1, 0, -1, -3, -2, -2, 1, 4, -1},             // Z
    {0, -1, -1, -1, -2, -1, -1, -1, -1, -1, -1, -1, -1, -1, -2, 0, 0, -2, -1, -1, -1, -1, -1},      // X
};

int blosum_index(char c) {
  const char u = char(std::toupper(static_cast<unsigned char>(c)));
  for (int i = 0; i < 23; ++i)
    if (kBlosumOrder[i] == u) return i;
  return 22;  // X
}

using Key = std::tuple<int, char>;  // residue number, insertion code

}  // namespace

int blosum62(char a, char b) { return kBlosum62[blosum_index(a)][blosum_index(b)]; }

char one_letter_code(const std::string& residue_name) {
  static const std::unordered_map<std::string, char> codes = {
      {"ALA", 'A'}, {"ARG", 'R'}, {"ASN", 'N'}, {"ASP", 'D'}, {"CYS", 'C'}, {"GLN", 'Q'}, {"GLU", 'E'},
      {"GLY", 'G'}, {"HIS", 'H'}, {"ILE", 'I'}, {"LEU", 'L'}, {"LYS", 'K'}, {"MET", 'M'}, {"PHE", 'F'},
      {"PRO", 'P'}, {"SER", 'S'}, {"THR", 'T'}, {"TRP", 'W'}, {"TYR", 'Y'}, {"VAL", 'V'},
      {"ASX", 'B'}, {"GLX", 'Z'}, {"UNK", 'X'}, {"SEC", 'U'}, {"PYL", 'O'},
      // protonation / disulfide variants of force fields
      {"HID", 'H'}, {"HIE", 'H'}, {"HIP", 'H'}, {"HSD", 'H'}, {"HSE", 'H'}, {"HSP", 'H'}, {"HISA", 'H'},
      {"HISB", 'H'}, {"HISD", 'H'}, {"HISE", 'H'}, {"HISH", 'H'}, {"CYX", 'C'}, {"CYM", 'C'}, {"ASH", 'D'},
      {"GLH", 'E'}, {"LYN", 'K'}, {"ARN", 'R'}, {"TYM", 'Y'},
      // common modified residues
      {"MSE", 'M'}, {"SEP", 'S'}, {"TPO", 'T'}, {"PTR", 'Y'}, {"HYP", 'P'}, {"MLY", 'K'}, {"CSO", 'C'},
      {"CSD", 'C'}, {"CME", 'C'}, {"KCX", 'K'}, {"LLP", 'K'}, {"PCA", 'E'}, {"CAS", 'C'},
      // nucleotides
      {"DA", 'A'}, {"DC", 'C'}, {"DG", 'G'}, {"DT", 'T'}, {"DU", 'U'}, {"A", 'A'}, {"C", 'C'}, {"G", 'G'},
      {"U", 'U'}, {"RA", 'A'}, {"RC", 'C'}, {"RG", 'G'}, {"RU", 'U'}};
  const auto it = codes.find(upper(residue_name));
  return it == codes.end() ? '\0' : it->second;
}

std::vector<PolymerResidue> polymer_residues(const Structure& s) {
  std::vector<PolymerResidue> out;
  std::map<std::tuple<std::string, int, char, std::string>, int> index;
  const Atom* previous = nullptr;  // the atom before, and the residue it went to (-1: none)
  int previous_residue = -1;
  for (int i = 0; i < int(s.atoms.size()); ++i) {
    const Atom& a = s.atoms[i];
    // An atom of the residue before it (the usual case): the same key, so the same outcome.
    if (previous && a.seqid == previous->seqid && a.icode == previous->icode && a.chain == previous->chain &&
        a.residue == previous->residue) {
      if (previous_residue >= 0) out[std::size_t(previous_residue)].atoms.push_back(i);
      continue;
    }
    previous = &a;
    previous_residue = -1;
    const char code = one_letter_code(a.residue);
    if (code == '\0') continue;
    const auto key = std::make_tuple(a.chain, a.seqid, a.icode, a.residue);
    auto it = index.find(key);
    if (it == index.end()) {
      it = index.emplace(key, int(out.size())).first;
      PolymerResidue r;
      r.chain = a.chain;
      r.seqid = a.seqid;
      r.icode = a.icode;
      r.name = a.residue;
      r.code = code;
      out.push_back(std::move(r));
    }
    out[it->second].atoms.push_back(i);
    previous_residue = it->second;
  }
  return out;
}

bool ResidueMatch::by_sequence() const {
  return std::any_of(chains.begin(), chains.end(), [](const ChainPairing& c) { return c.by_sequence; });
}

SequenceAlignment align_sequences(const std::string& a, const std::string& b, const ResidueMatchingOptions& o) {
  const int n = int(a.size()), m = int(b.size());
  const int neg = INT_MIN / 4;
  const std::size_t w = std::size_t(m) + 1, cells = (std::size_t(n) + 1) * w;
  // Three states: M (a_i with b_j), X (a_i against a gap), Y (b_j against a gap); each cell
  // stores its score and the state it came from.
  std::vector<int> M(cells, neg), X(cells, neg), Y(cells, neg);
  std::vector<std::uint8_t> fromM(cells, 0), fromX(cells, 0), fromY(cells, 0);
  auto at = [w](int i, int j) { return std::size_t(i) * w + std::size_t(j); };
  auto end_gap = [&](int len) { return o.free_end_gaps ? 0 : -(o.gap_open + (len - 1) * o.gap_extend); };
  M[at(0, 0)] = 0;
  for (int i = 1; i <= n; ++i) {
    X[at(i, 0)] = end_gap(i);
    fromX[at(i, 0)] = i == 1 ? 0 : 1;
  }
  for (int j = 1; j <= m; ++j) {
    Y[at(0, j)] = end_gap(j);
    fromY[at(0, j)] = j == 1 ? 0 : 2;
  }
  auto best3 = [](int m_, int x_, int y_, std::uint8_t& from) {
    int v = m_;
    from = 0;
    if (x_ > v) { v = x_; from = 1; }
    if (y_ > v) { v = y_; from = 2; }
    return v;
  };
  // Each residue's BLOSUM62 row/column once, not per cell (the lookup upper-cases and searches).
  std::vector<int> row_a(static_cast<std::size_t>(n)), column_b(static_cast<std::size_t>(m));
  for (int i = 0; i < n; ++i) row_a[std::size_t(i)] = blosum_index(a[std::size_t(i)]);
  for (int j = 0; j < m; ++j) column_b[std::size_t(j)] = blosum_index(b[std::size_t(j)]);
  for (int i = 1; i <= n; ++i) {
    const signed char* scores = kBlosum62[row_a[std::size_t(i - 1)]];
    for (int j = 1; j <= m; ++j) {
      const std::size_t c = at(i, j), d = at(i - 1, j - 1), u = at(i - 1, j), l = at(i, j - 1);
      M[c] = scores[column_b[std::size_t(j - 1)]] + best3(M[d], X[d], Y[d], fromM[c]);
      X[c] = best3(M[u] - o.gap_open, X[u] - o.gap_extend, Y[u] - o.gap_open, fromX[c]);
      Y[c] = best3(M[l] - o.gap_open, X[l] - o.gap_open, Y[l] - o.gap_extend, fromY[c]);
    }
  }
  // End cell: (n, m), or with free end gaps anywhere on the last row or column.
  int bi = n, bj = m, bstate = 0, best = neg;
  auto consider = [&](int i, int j) {
    const std::size_t c = at(i, j);
    const int v[3] = {M[c], X[c], Y[c]};
    for (int s = 0; s < 3; ++s)
      if (v[s] > best) { best = v[s]; bi = i; bj = j; bstate = s; }
  };
  if (o.free_end_gaps) {
    for (int j = 0; j <= m; ++j) consider(n, j);
    for (int i = 0; i < n; ++i) consider(i, m);
  } else {
    consider(n, m);
  }
  SequenceAlignment out;
  out.score = (n == 0 && m == 0) ? 0 : best;
  int i = bi, j = bj, state = bstate;
  while (i > 0 || j > 0) {
    const std::size_t c = at(i, j);
    if (state == 0) {
      out.pairs.emplace_back(i - 1, j - 1);
      if (std::toupper(static_cast<unsigned char>(a[i - 1])) == std::toupper(static_cast<unsigned char>(b[j - 1])))
        ++out.identities;
      state = fromM[c];
      --i;
      --j;
    } else if (state == 1) {
      state = fromX[c];
      --i;
    } else {
      state = fromY[c];
      --j;
    }
  }
  std::reverse(out.pairs.begin(), out.pairs.end());
  return out;
}

ResidueMatch match_residues(const Structure& source, const Structure& target, const ResidueMatchingOptions& o) {
  ResidueMatch out;
  out.source = polymer_residues(source);
  out.target = polymer_residues(target);
  auto chains_of = [](const std::vector<PolymerResidue>& rs) {
    std::vector<std::string> order;
    std::map<std::string, std::vector<int>> members;
    for (int i = 0; i < int(rs.size()); ++i) {
      if (!members.count(rs[i].chain)) order.push_back(rs[i].chain);
      members[rs[i].chain].push_back(i);
    }
    return std::make_pair(order, members);
  };
  const auto [s_order, s_members] = chains_of(out.source);
  const auto [t_order, t_members] = chains_of(out.target);

  // Pair chains: same id first, then the rest in file order.
  std::vector<std::pair<std::string, std::string>> chain_pairs;
  std::set<std::string> s_used, t_used;
  for (const std::string& c : s_order)
    if (t_members.count(c)) {
      chain_pairs.emplace_back(c, c);
      s_used.insert(c);
      t_used.insert(c);
    }
  std::vector<std::string> s_rest, t_rest;
  for (const std::string& c : s_order) if (!s_used.count(c)) s_rest.push_back(c);
  for (const std::string& c : t_order) if (!t_used.count(c)) t_rest.push_back(c);
  for (std::size_t k = 0; k < std::min(s_rest.size(), t_rest.size()); ++k) chain_pairs.emplace_back(s_rest[k], t_rest[k]);

  for (const auto& [sc, tc] : chain_pairs) {
    const std::vector<int>& rs = s_members.at(sc);
    const std::vector<int>& rt = t_members.at(tc);
    std::map<Key, int> t_by_number;
    for (int k : rt) t_by_number.emplace(Key(out.target[k].seqid, out.target[k].icode), k);
    std::vector<std::pair<int, int>> by_number;
    int same = 0;
    for (int k : rs) {
      const auto it = t_by_number.find(Key(out.source[k].seqid, out.source[k].icode));
      if (it == t_by_number.end()) continue;
      by_number.emplace_back(k, it->second);
      if (out.source[k].code == out.target[it->second].code) ++same;
    }
    ChainPairing cp;
    cp.source_chain = sc;
    cp.target_chain = tc;
    const double common = double(by_number.size());
    cp.numbering_agreement = common > 0 ? same / common : 0.0;
    const bool agrees = common > 0 && common >= o.numbering_overlap * double(std::min(rs.size(), rt.size())) &&
                        same >= o.numbering_agreement * common;
    std::vector<std::pair<int, int>> pairs;
    if (agrees) {
      pairs = by_number;
    } else {
      cp.by_sequence = true;
      std::string seq_s, seq_t;
      for (int k : rs) seq_s += out.source[k].code;
      for (int k : rt) seq_t += out.target[k].code;
      // Ties in the traceback depend on which sequence is first; aligning in one canonical
      // order makes (S, T) and (T, S) pair the same residues, so their RMSDs agree.
      if (seq_s <= seq_t) {
        for (const auto& [i, j] : align_sequences(seq_s, seq_t, o).pairs) pairs.emplace_back(rs[i], rt[j]);
      } else {
        for (const auto& [j, i] : align_sequences(seq_t, seq_s, o).pairs) pairs.emplace_back(rs[i], rt[j]);
        std::sort(pairs.begin(), pairs.end());
      }
    }
    cp.matched = int(pairs.size());
    for (const auto& [i, j] : pairs)
      if (out.source[i].code == out.target[j].code) ++cp.identical;
    out.pairs.insert(out.pairs.end(), pairs.begin(), pairs.end());
    out.chains.push_back(cp);
  }
  return out;
}

}  // namespace surfdiff
