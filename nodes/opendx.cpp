#include "nodes/opendx.hpp"

#include <unistd.h>  // for getpid

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "nodes/error.hpp"  // for InputError

namespace surfdiff {

namespace {

// Tolerance, in lattice units, for positions that lie on a face up to float rounding.
constexpr double kFaceTolerance = 1e-4;

// Maps a world coordinate to (cell, fraction) on one axis; false when outside the box.
inline bool locate(double u, int n, int& i, double& f) {
  if (!(u >= -kFaceTolerance && u <= double(n - 1) + kFaceTolerance)) return false;  // also NaN
  if (u < 0) u = 0;
  if (u > double(n - 1)) u = double(n - 1);
  i = std::min(static_cast<int>(u), n - 2);
  f = u - double(i);
  return true;
}

std::string quoted(const char* b, const char* e) {
  std::string s(b, std::size_t(e - b));
  if (s.size() > 40) s = s.substr(0, 40) + "...";
  return "'" + s + "'";
}

// Splits a header line (comment already removed) into whitespace-separated tokens.
std::vector<std::string> tokens_of(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> t;
  for (std::string w; in >> w;) t.push_back(w);
  return t;
}

bool parse_double(const std::string& s, double& v) {
  const char* b = s.data();
  const char* e = b + s.size();
  if (b != e && *b == '+') ++b;
  auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(v);
}

bool parse_int(const std::string& s, long long& v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Index of the token after `key` in t, or t.size() when key is absent.
std::size_t after(const std::vector<std::string>& t, const char* key) {
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] == key) return i + 1;
  return t.size();
}

struct Header {
  long long counts[3] = {0, 0, 0};
  bool have_counts = false;
  double origin[3] = {0, 0, 0};
  bool have_origin = false;
  double delta[3][3] = {};
  int deltas = 0;
  long long items = -1;
  bool data_follows = false;
};

// Reads three numbers following position `from` of t.
template <class T, class Parse>
bool three(const std::vector<std::string>& t, std::size_t from, T out[3], Parse parse) {
  if (from + 3 > t.size()) return false;
  for (int a = 0; a < 3; ++a)
    if (!parse(t[from + a], out[a])) return false;
  return true;
}

void parse_header_line(const std::vector<std::string>& t, int line_no, Header& h,
                       const std::string& where) {
  const std::string at = " (line " + std::to_string(line_no) + ")";
  if (t[0] == "object") {
    const std::size_t c = after(t, "class");
    const std::string cls = c < t.size() ? t[c] : "";
    if (cls == "gridpositions") {
      if (!three(t, after(t, "counts"), h.counts, parse_int))
        throw InputError(where, "gridpositions needs 'counts nx ny nz'" + at);
      for (long long n : h.counts)
        if (n < 2) throw InputError(where, "wrong counts: each axis needs at least 2 nodes, got " +
                                               std::to_string(n) + at);
      h.have_counts = true;
    } else if (cls == "gridconnections") {
      long long c2[3];
      if (h.have_counts && three(t, after(t, "counts"), c2, parse_int))
        for (int a = 0; a < 3; ++a)
          if (c2[a] != h.counts[a])
            throw InputError(where, "wrong counts: gridconnections counts differ from gridpositions" + at);
    } else if (cls == "array") {
      const std::size_t i = after(t, "items");
      if (i >= t.size() || !parse_int(t[i], h.items) || h.items < 0)
        throw InputError(where, "array needs 'items N'" + at);
      const std::size_t d = after(t, "data");
      if (d >= t.size() || t[d] != "follows") throw InputError(where, "array without 'data follows'" + at);
      if (t.size() > d + 1) throw InputError(where, "values on the 'data follows' line are not supported" + at);
      h.data_follows = true;
    } else if (cls != "field") {
      throw InputError(where, "unknown object class '" + cls + "'" + at);
    }
  } else if (t[0] == "origin") {
    if (!three(t, 1, h.origin, parse_double)) throw InputError(where, "origin needs three numbers" + at);
    h.have_origin = true;
  } else if (t[0] == "delta") {
    if (h.deltas == 3) throw InputError(where, "more than three delta lines" + at);
    if (!three(t, 1, h.delta[h.deltas], parse_double)) throw InputError(where, "delta needs three numbers" + at);
    ++h.deltas;
  } else if (t[0] != "attribute" && t[0] != "component") {
    throw InputError(where, "unexpected header line starting '" + t[0] + "'" + at);
  }
}

void check_header(const Header& h, const std::string& where) {
  if (!h.data_follows && h.have_counts)
    throw InputError(where, "truncated file: the header ends before 'object 3 class array ... data follows'");
  if (!h.have_counts) throw InputError(where, "missing 'object 1 class gridpositions counts nx ny nz'");
  if (!h.have_origin) throw InputError(where, "missing 'origin'");
  if (h.deltas != 3) throw InputError(where, "needs three 'delta' lines, found " + std::to_string(h.deltas));
  for (int a = 0; a < 3; ++a) {
    const double d = h.delta[a][a];
    for (int b = 0; b < 3; ++b)
      if (b != a && std::fabs(h.delta[a][b]) > 1e-6 * std::fabs(d))
        throw InputError(where, "non-orthogonal delta: delta line " + std::to_string(a + 1) +
                                    " has an off-diagonal entry (only axis-aligned maps are supported)");
    if (!(d > 0)) throw InputError(where, "non-positive delta on axis " + std::string(1, "xyz"[a]));
  }
  // The product in double first: counts near 2^63 would overflow a long long (found by fuzz_dx).
  const double nodes = double(h.counts[0]) * double(h.counts[1]) * double(h.counts[2]);
  if (nodes > double(1LL << 31))
    throw InputError(where, "map too large (" + std::to_string(h.counts[0]) + "·" + std::to_string(h.counts[1]) + "·" +
                                std::to_string(h.counts[2]) + " nodes, at most 2^31)");
  const long long n = h.counts[0] * h.counts[1] * h.counts[2];
  if (!h.data_follows) throw InputError(where, "truncated file: no 'object 3 class array ... data follows'");
  if (h.items != n)
    throw InputError(where, "wrong counts: items " + std::to_string(h.items) + " but counts give " +
                                std::to_string(h.counts[0]) + "·" + std::to_string(h.counts[1]) + "·" +
                                std::to_string(h.counts[2]) + " = " + std::to_string(n));
}

bool is_dx_keyword(const char* b, const char* e) {
  static const char* const words[] = {"attribute", "object", "component", "end"};
  for (const char* w : words)
    if (std::size_t(e - b) == std::strlen(w) && std::equal(b, e, w)) return true;
  return false;
}

}  // namespace

Vec3 GridMap::upper() const {
  return {origin.x + float(nx - 1) * delta.x, origin.y + float(ny - 1) * delta.y,
          origin.z + float(nz - 1) * delta.z};
}

bool GridMap::contains(const Vec3& p) const {
  int i;
  double f;
  return nx >= 2 && ny >= 2 && nz >= 2 &&
         locate((double(p.x) - origin.x) / delta.x, nx, i, f) &&
         locate((double(p.y) - origin.y) / delta.y, ny, i, f) &&
         locate((double(p.z) - origin.z) / delta.z, nz, i, f);
}

float GridMap::sample(const Vec3& p) const {
  int i, j, k;
  double fx, fy, fz;
  if (nx < 2 || ny < 2 || nz < 2 || !locate((double(p.x) - origin.x) / delta.x, nx, i, fx) ||
      !locate((double(p.y) - origin.y) / delta.y, ny, j, fy) ||
      !locate((double(p.z) - origin.z) / delta.z, nz, k, fz))
    return std::numeric_limits<float>::quiet_NaN();
  auto lerp_x = [&](int jj, int kk) {
    return double(at(i, jj, kk)) * (1 - fx) + double(at(i + 1, jj, kk)) * fx;
  };
  const double c0 = lerp_x(j, k) * (1 - fy) + lerp_x(j + 1, k) * fy;
  const double c1 = lerp_x(j, k + 1) * (1 - fy) + lerp_x(j + 1, k + 1) * fy;
  return float(c0 * (1 - fz) + c1 * fz);
}

GridMap parse_opendx(const std::string& text, const std::string& where) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(where, "empty file");
  Header h;
  std::size_t pos = 0;
  int line_no = 0;
  while (!h.data_follows) {
    if (pos >= text.size()) break;
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (line.find('\0') != std::string::npos) throw InputError(where, "binary data, not an OpenDX text map");
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    const std::vector<std::string> t = tokens_of(line);
    if (!t.empty()) parse_header_line(t, line_no, h, where);
  }
  check_header(h, where);
  pos = std::min(pos, text.size());

  GridMap map;
  map.origin = Vec3(float(h.origin[0]), float(h.origin[1]), float(h.origin[2]));
  map.delta = Vec3(float(h.delta[0][0]), float(h.delta[1][1]), float(h.delta[2][2]));
  map.nx = int(h.counts[0]);
  map.ny = int(h.counts[1]);
  map.nz = int(h.counts[2]);
  map.values.assign(std::size_t(h.items), 0.0f);

  // Values come with z fastest, then y, then x; stored x fastest.
  const char* p = text.data() + pos;
  const char* end = text.data() + text.size();
  long long count = 0;
  int i = 0, j = 0, k = 0;
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; };
  auto line_of = [&](const char* q) { return std::to_string(line_no + 1 + std::count(text.data() + pos, q, '\n')); };
  while (count < h.items) {
    while (p < end && is_space(*p)) ++p;
    if (p < end && *p == '#') {
      while (p < end && *p != '\n') ++p;
      continue;
    }
    if (p >= end)
      throw InputError(where, "truncated file: " + std::to_string(count) + " of " + std::to_string(h.items) + " values");
    const char* b = p;
    while (p < end && !is_space(*p) && *p != '#') ++p;
    if (is_dx_keyword(b, p))
      throw InputError(where, "fewer values than counts: " + std::to_string(count) + " of " +
                                  std::to_string(h.items) + " before " + quoted(b, p) + " (line " + line_of(b) + ")");
    double v;
    const char* nb = (*b == '+') ? b + 1 : b;
    auto r = std::from_chars(nb, p, v);
    if (r.ec != std::errc() || r.ptr != p || !std::isfinite(v) ||
        std::fabs(v) > double(std::numeric_limits<float>::max()))
      throw InputError(where, "garbage value " + quoted(b, p) + " (value " + std::to_string(count + 1) + " of " +
                                  std::to_string(h.items) + ", line " + line_of(b) + ")");
    map.values[map.index(i, j, k)] = float(v);
    ++count;
    if (++k == map.nz) {
      k = 0;
      if (++j == map.ny) { j = 0; ++i; }
    }
  }
  // Anything after the values must be DX trailer lines, not more numbers.
  while (p < end) {
    while (p < end && is_space(*p)) ++p;
    if (p >= end) break;
    if (*p == '#') { while (p < end && *p != '\n') ++p; continue; }
    const char* b = p;
    while (p < end && !is_space(*p)) ++p;
    double v;
    auto r = std::from_chars(*b == '+' ? b + 1 : b, p, v);
    if (r.ec == std::errc() && r.ptr == p)
      throw InputError(where, "more values than items " + std::to_string(h.items) + " (wrong counts?)");
    while (p < end && *p != '\n') ++p;  // rest of a trailer line
  }
  return map;
}

GridMap read_opendx(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open OpenDX map (" + std::string(std::strerror(errno)) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return parse_opendx(ss.str(), path);
}

void write_opendx(const std::string& path, const GridMap& map, const OpenDxWriteOptions& options) {
  if (map.nx < 2 || map.ny < 2 || map.nz < 2 || map.values.size() != std::size_t(map.nx) * map.ny * map.nz)
    throw InputError(path, "cannot write a map whose values do not match its counts");
  static std::atomic<unsigned> serial{0};
  const std::string tmp = path + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(serial++);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path, "cannot write (" + std::string(std::strerror(errno)) + ")");
  const int digits = std::max(1, std::min(options.digits, 17));
  std::string comment = options.comment;
  for (char& c : comment)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(f, "# %s\n", comment.c_str());
  std::fprintf(f, "object 1 class gridpositions counts %d %d %d\n", map.nx, map.ny, map.nz);
  std::fprintf(f, "origin %.9e %.9e %.9e\n", map.origin.x, map.origin.y, map.origin.z);
  std::fprintf(f, "delta %.9e 0.000000e+00 0.000000e+00\n", map.delta.x);
  std::fprintf(f, "delta 0.000000e+00 %.9e 0.000000e+00\n", map.delta.y);
  std::fprintf(f, "delta 0.000000e+00 0.000000e+00 %.9e\n", map.delta.z);
  std::fprintf(f, "object 2 class gridconnections counts %d %d %d\n", map.nx, map.ny, map.nz);
  std::fprintf(f, "object 3 class array type double rank 0 items %zu data follows\n", map.values.size());
  std::size_t n = 0;
  for (int i = 0; i < map.nx; ++i)
    for (int j = 0; j < map.ny; ++j)
      for (int k = 0; k < map.nz; ++k) {
        std::fprintf(f, "%.*e", digits - 1, double(map.at(i, j, k)));
        std::fputc(++n % 3 == 0 ? '\n' : ' ', f);
      }
  if (n % 3 != 0) std::fputc('\n', f);
  std::fprintf(f, "attribute \"dep\" string \"positions\"\n");
  std::fprintf(f, "object \"regular positions regular connections\" class field\n");
  std::fprintf(f, "component \"positions\" value 1\ncomponent \"connections\" value 2\ncomponent \"data\" value 3\n");
  const bool ok = !std::ferror(f);
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw InputError(path, "write error");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InputError(path, "cannot rename the written map into place (" + why + ")");
  }
}

}  // namespace surfdiff
