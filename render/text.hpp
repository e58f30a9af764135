// Text for colour bars and plot labels with stb_easy_font's bitmap glyphs.
#pragma once

// Text for colour bars and plot labels: stb_easy_font's segment glyphs (ASCII 32–126), drawn
// into an Image at an integer scale (1: glyphs 6 pixels apart, 7 high above the baseline, 12-pixel lines).

#include <string>

#include "render/image.hpp"  // for Image, Rgba

namespace surfdiff::render {

int text_width(const std::string& text, int scale = 1);   // pixels
int text_height(const std::string& text, int scale = 1);  // pixels, from the top of the first line

// Draws text with its top-left corner at (x, y); characters outside ASCII 32–126 draw as '?'.
void draw_text(Image& image, int x, int y, const std::string& text, Rgba colour, int scale = 1);

// Like draw_text, but reading bottom to top (a vertical label); (x, y) is the top-left corner
// of the rotated text's bounding box.
void draw_text_vertical(Image& image, int x, int y, const std::string& text, Rgba colour, int scale = 1);

}  // namespace surfdiff::render
