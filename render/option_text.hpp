// Parsing of render options written as text ("1024x768", "1,0,0", "0,5").
#pragma once

// Parsing of the render options written as text ("1024x768", "1,0,0", "0,5"), for the
// render, plot and view subcommands; errors are InputError naming the option.

#include <string>
#include <utility>

#include "nodes/vec3.hpp"  // for Vec3

namespace surfdiff::render {

// "WxH" with 1 ≤ W, H ≤ 8192.
std::pair<int, int> parse_size(const std::string& text, const std::string& option = "--size");
// "x,y,z", not all zero.
Vec3 parse_direction(const std::string& text, const std::string& option = "--view");
// "i,j": two whole numbers ≥ 0 (a matrix cell).
std::pair<int, int> parse_cell(const std::string& text, const std::string& option);
// "lo,hi" with lo < hi.
std::pair<float, float> parse_range(const std::string& text, const std::string& option = "--range");

}  // namespace surfdiff::render
