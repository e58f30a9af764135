// Guards against inputs gemmi 0.5.7 mishandles (the header says which and why).
#include "nodes/gemmi_guards.hpp"

#include <gemmi/cifdoc.hpp>

#include <cstddef>

#include "nodes/error.hpp"

namespace surfdiff {

void refuse_integers_beyond_int(const gemmi::cif::Block& block, const std::string& path) {
  const auto check = [&](const std::string& tag, const std::string& value) {
    std::size_t i = 0;
    while (i < value.size() && (value[i] == ' ' || value[i] == '\t')) ++i;
    const bool negative = i < value.size() && value[i] == '-';
    if (i < value.size() && (value[i] == '-' || value[i] == '+')) ++i;
    unsigned long long magnitude = 0;
    const unsigned long long limit = negative ? 2147483648ull : 2147483647ull;
    for (; i < value.size() && value[i] >= '0' && value[i] <= '9'; ++i) {
      magnitude = magnitude * 10 + unsigned(value[i] - '0');
      if (magnitude > limit) {
        std::string shown = value.substr(0, 24) + (value.size() > 24 ? "..." : "");
        for (char& c : shown)
          if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
        throw InputError(path, tag + ": the integer in '" + shown + "' is out of range (beyond 32 bits)");
      }
    }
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

namespace {

// gemmi's is_record_type: the first four bytes, each compared with bit 0x20 (case) cleared.
bool is_connection_record(const char* p, std::size_t n) {
  if (n < 4) return false;
  const auto is = [&](const char* r) {
    for (int i = 0; i < 4; ++i)
      if ((static_cast<unsigned char>(p[i]) & ~0x20u) != static_cast<unsigned char>(r[i])) return false;
    return true;
  };
  return is("LINK") || is("SSBO") || is("CISP");
}

}  // namespace

std::optional<std::string> pad_connection_records(const std::string& text) {
  constexpr std::size_t width = 80;
  std::optional<std::string> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::size_t next = nl == std::string::npos ? text.size() : nl + 1;
    std::size_t content_end = nl == std::string::npos ? text.size() : nl;
    if (content_end > pos && text[content_end - 1] == '\r') --content_end;
    const std::size_t len = content_end - pos;
    if (len < width && is_connection_record(text.data() + pos, len)) {
      if (!out) {
        out.emplace();
        out->reserve(text.size() + 1024);
        out->append(text, 0, pos);
      }
      out->append(text, pos, len);
      out->append(width - len, ' ');
      out->append(text, content_end, next - content_end);
    } else if (out) {
      out->append(text, pos, next - pos);
    }
    pos = next;
  }
  return out;
}

}  // namespace surfdiff
