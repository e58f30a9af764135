// Guards against inputs gemmi 0.5.7 mishandles (the header says which and why).
#include "nodes/gemmi_guards.hpp"

#include <gemmi/cifdoc.hpp>
#include <gemmi/util.hpp>  // istarts_with

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "nodes/error.hpp"

namespace surfdiff {

namespace {

// gemmi's is_space: the bytes 9-13 and 32.
bool is_gemmi_space(char c) { return c == ' ' || (c >= '\t' && c <= '\r'); }

// Whether p[0..n), read the way gemmi::string_to_int reads it (spaces, a sign, then digits; it
// stops at anything else), holds an integer that does not fit an int.
bool leading_integer_beyond_int(const char* p, std::size_t n) {
  std::size_t i = 0;
  while (i < n && is_gemmi_space(p[i])) ++i;
  const bool negative = i < n && p[i] == '-';
  if (i < n && (p[i] == '-' || p[i] == '+')) ++i;
  const unsigned long long limit = negative ? 2147483648ull : 2147483647ull;
  unsigned long long magnitude = 0;
  for (; i < n && p[i] >= '0' && p[i] <= '9'; ++i) {
    magnitude = magnitude * 10 + unsigned(p[i] - '0');
    if (magnitude > limit) return true;
  }
  return false;
}

// At most `width` bytes of `text` for a message, other than printable ASCII shown as '?'.
std::string shown(const std::string& text, std::size_t width) {
  std::string out = text.substr(0, width) + (text.size() > width ? "..." : "");
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return out;
}

}  // namespace

void refuse_integers_beyond_int(const gemmi::cif::Block& block, const std::string& path) {
  const auto check = [&](const std::string& tag, const std::string& value) {
    if (leading_integer_beyond_int(value.data(), value.size()))
      throw InputError(path, tag + ": the integer in '" + shown(value, 24) + "' is out of range (beyond 32 bits)");
  };
  for (const gemmi::cif::Item& item : block.items) {
    if (item.type == gemmi::cif::ItemType::Pair) {
      check(item.pair[0], item.pair[1]);
    } else if (item.type == gemmi::cif::ItemType::Loop) {
      const gemmi::cif::Loop& loop = item.loop;
      const std::size_t width = loop.tags.size();
      for (std::size_t v = 0; width > 0 && v < loop.values.size(); ++v) check(loop.tags[v % width], loop.values[v]);
    } else if (item.type == gemmi::cif::ItemType::Frame) {
      refuse_integers_beyond_int(item.frame, path);
    }
  }
}

void drop_assembly_tables(gemmi::cif::Block& block, const std::string& path) {
  const std::string prefix = "_pdbx_struct_assembly";
  for (gemmi::cif::Item& item : block.items) {
    if (item.type == gemmi::cif::ItemType::Pair) {
      if (gemmi::istarts_with(item.pair[0], prefix)) item.erase();
    } else if (item.type == gemmi::cif::ItemType::Loop) {
      const std::vector<std::string>& tags = item.loop.tags;
      const auto assembly = [&](const std::string& tag) { return gemmi::istarts_with(tag, prefix); };
      if (std::none_of(tags.begin(), tags.end(), assembly)) continue;
      const auto other = std::find_if_not(tags.begin(), tags.end(), assembly);
      if (other != tags.end())
        throw InputError(path, "line " + std::to_string(item.line_number) + ": a loop mixes " + prefix +
                                   " tags with '" + shown(*other, 40) + "'");
      item.erase();
    }
  }
}

namespace {

// gemmi's is_record_type: the first four bytes, each compared with bit 0x20 (case) cleared.
bool is_record(const char* p, std::size_t n, const char* record) {
  if (n < 4) return false;
  for (int i = 0; i < 4; ++i)
    if ((static_cast<unsigned char>(p[i]) & ~0x20u) != static_cast<unsigned char>(record[i])) return false;
  return true;
}

// The records gemmi reads at columns a shorter line does not have.
bool is_padded_record(const char* p, std::size_t n) {
  return is_record(p, n, "LINK") || is_record(p, n, "SSBO") || is_record(p, n, "CISP") || is_record(p, n, "DBRE");
}

}  // namespace

std::optional<std::string> fit_pdb_lines_for_gemmi(const std::string& text) {
  constexpr std::size_t width = 80, longest = 120;  // longest: gemmi's max_line_length
  std::optional<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t next = nl == std::string::npos ? text.size() : nl + 1;
    std::size_t content_end = nl == std::string::npos ? text.size() : nl;
    if (content_end > pos && text[content_end - 1] == '\r') --content_end;
    const std::size_t len = content_end - pos;
    const bool pad = len < width && is_padded_record(text.data() + pos, len);
    if ((pad || len > longest) && !out) {
      out.emplace();
      out->reserve(text.size() + 1024);
      out->append(text, 0, pos);
    }
    if (pad) {
      out->append(text, pos, len);
      out->append(width - len, ' ');
      out->append(text, content_end, next - content_end);
    } else if (len > longest) {
      out->append(text, pos, longest);
      out->append(text, content_end, next - content_end);
    } else if (out) {
      out->append(text, pos, next - pos);
    }
    pos = next;
  }
  return out;
}

void refuse_pdb_integers_beyond_int(const std::string& text, const std::string& path) {
  // gemmi: DBREF2 when the sixth byte is '2'; seqBegin read_int(line+45, 10), seqEnd
  // read_int(line+57, 10).
  struct Field { std::size_t begin; const char* columns; };
  constexpr Field fields[] = {{45, "46-55"}, {57, "58-67"}};
  std::size_t pos = 0, line = 1;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t end = nl == std::string::npos ? text.size() : nl;
    const std::size_t len = end - pos;
    if (len > 5 && text[pos + 5] == '2' && is_record(text.data() + pos, len, "DBRE")) {
      for (const Field& f : fields) {
        if (f.begin >= len) continue;
        const std::size_t n = std::min<std::size_t>(10, len - f.begin);
        if (leading_integer_beyond_int(text.data() + pos + f.begin, n))
          throw InputError(path, "line " + std::to_string(line) + ": DBREF2 record: the sequence number '" +
                                     shown(text.substr(pos + f.begin, n), 10) + "' in columns " + f.columns +
                                     " is out of range (beyond 32 bits)");
      }
    }
    pos = end + 1;
    ++line;
  }
}

}  // namespace surfdiff
