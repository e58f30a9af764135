#include "render/text.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include <stb_easy_font.h>  // for stb_easy_font_print, _width, _height (static functions)
#pragma GCC diagnostic pop

namespace surfdiff::render {

namespace {

std::string printable(const std::string& text) {
  std::string s = text;
  for (char& c : s)
    if ((c < 32 || c > 126) && c != '\n') c = '?';
  return s;
}

}  // namespace

int text_width(const std::string& text, int scale) {
  std::string s = printable(text);
  return stb_easy_font_width(s.data()) * scale;
}

int text_height(const std::string& text, int scale) {
  std::string s = printable(text);
  return stb_easy_font_height(s.data()) * scale;
}

void draw_text(Image& image, int x, int y, const std::string& text, Rgba colour, int scale) {
  std::string s = printable(text);
  // stb_easy_font emits axis-aligned quads (4 vertices of 16 bytes: x, y, z, rgba), one per
  // stroke: at most a dozen (768 bytes) for any glyph.
  std::vector<char> buffer(s.size() * 1024 + 64);
  unsigned char rgba[4] = {colour.r, colour.g, colour.b, colour.a};
  const int quads = stb_easy_font_print(0, 0, s.data(), rgba, buffer.data(), int(buffer.size()));
  for (int q = 0; q < quads; ++q) {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
    for (int v = 0; v < 4; ++v) {
      const float* p = reinterpret_cast<const float*>(buffer.data() + (q * 4 + v) * 16);
      x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]);
      y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
    }
    image.fill_rect(x + int(std::lround(x0 * float(scale))), y + int(std::lround(y0 * float(scale))),
                    x + int(std::lround(x1 * float(scale))), y + int(std::lround(y1 * float(scale))), colour);
  }
}

void draw_text_vertical(Image& image, int x, int y, const std::string& text, Rgba colour, int scale) {
  const int w = std::max(1, text_width(text, scale)), h = std::max(1, text_height(text, scale));
  Image label(w, h);
  draw_text(label, 0, 0, text, colour, scale);
  image.draw(label.rotated_ccw(), x, y);
}

}  // namespace surfdiff::render
