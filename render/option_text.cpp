#include "render/option_text.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "nodes/error.hpp"

namespace surfdiff::render {

namespace {

std::vector<double> numbers(const std::string& text, char separator, const std::string& option) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, separator)) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0' || !std::isfinite(v))
      throw InputError(option, "'" + item + "' in '" + text + "' is not a number");
    out.push_back(v);
  }
  if (!text.empty() && text.back() == separator) throw InputError(option, "trailing '" + std::string(1, separator) + "' in '" + text + "'");
  return out;
}

}  // namespace

std::pair<int, int> parse_size(const std::string& text, const std::string& option) {
  const auto x = text.find_first_of("xX");
  if (x == std::string::npos) throw InputError(option, "expected WIDTHxHEIGHT, got '" + text + "'");
  const std::vector<double> w = numbers(text.substr(0, x), ',', option), h = numbers(text.substr(x + 1), ',', option);
  if (w.size() != 1 || h.size() != 1 || w[0] != std::floor(w[0]) || h[0] != std::floor(h[0]) || w[0] < 1 ||
      h[0] < 1 || w[0] > 8192 || h[0] > 8192)
    throw InputError(option, "expected WIDTHxHEIGHT with whole numbers from 1 to 8192, got '" + text + "'");
  return {int(w[0]), int(h[0])};
}

Vec3 parse_direction(const std::string& text, const std::string& option) {
  const std::vector<double> v = numbers(text, ',', option);
  if (v.size() != 3) throw InputError(option, "expected x,y,z, got '" + text + "'");
  const Vec3 d{float(v[0]), float(v[1]), float(v[2])};
  if (norm(d) == 0) throw InputError(option, "the direction must not be zero");
  return d;
}

std::pair<int, int> parse_cell(const std::string& text, const std::string& option) {
  const std::vector<double> v = numbers(text, ',', option);
  if (v.size() != 2 || v[0] < 0 || v[1] < 0 || v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] > 1e6 ||
      v[1] > 1e6)
    throw InputError(option, "expected I,J (whole numbers from 0), got '" + text + "'");
  return {int(v[0]), int(v[1])};
}

std::pair<float, float> parse_range(const std::string& text, const std::string& option) {
  const std::vector<double> v = numbers(text, ',', option);
  if (v.size() != 2) throw InputError(option, "expected LO,HI, got '" + text + "'");
  if (!(v[1] > v[0])) throw InputError(option, "HI must be greater than LO in '" + text + "'");
  return {float(v[0]), float(v[1])};
}

}  // namespace surfdiff::render
