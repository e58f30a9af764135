#include "render/colour_bar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/text.hpp"

namespace surfdiff::render {

std::vector<double> nice_ticks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) {
    if (std::isfinite(lo)) ticks.push_back(lo);
    return ticks;
  }
  const double raw = (hi - lo) / std::max(1, count - 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * p;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) {
      step = m * p;
      break;
    }
  const double eps = 1e-9 * (hi - lo);
  for (double k = std::ceil((lo - eps) / step); k * step <= hi + eps; k += 1)
    ticks.push_back(k == 0 ? 0.0 : k * step);
  return ticks;
}

std::string tick_text(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", value);
  return buf;
}

namespace {
int labels_width(const ColourScale& scale, const ColourBarStyle& style) {
  int w = 0;
  for (double t : nice_ticks(scale.min(), scale.max())) w = std::max(w, text_width(tick_text(t), style.text_scale));
  return style.tick_length + 3 * style.text_scale + w;
}
}  // namespace

int colour_bar_width(const ColourScale& scale, int w, const ColourBarStyle& style) {
  return std::max(w + labels_width(scale, style), text_width(scale.label, style.text_scale));
}

int draw_colour_bar(Image& image, int x, int y, int w, int h, const ColourScale& scale, const ColourBarStyle& style) {
  const float lo = scale.min(), hi = scale.max();
  for (int row = 0; row < h; ++row) {
    const float f = h > 1 ? 1.0f - float(row) / float(h - 1) : 1.0f;
    Colour c = scale(lo + f * (hi - lo));
    c.a = 1;
    image.fill_rect(x, y + row, x + w, y + row + 1, to_rgba(c));
  }
  image.frame_rect(x, y, x + w, y + h, style.text);
  const int glyph = 7 * style.text_scale;  // visible height of a digit
  for (double t : nice_ticks(lo, hi)) {
    const float f = hi > lo ? float((t - lo) / (hi - lo)) : 0.0f;
    const int ty = y + int(std::lround((1.0f - f) * float(h - 1)));
    image.fill_rect(x + w, ty, x + w + style.tick_length, ty + 1, style.text);
    draw_text(image, x + w + style.tick_length + 3 * style.text_scale, ty - glyph / 2, tick_text(t), style.text,
              style.text_scale);
  }
  draw_text(image, x, y - glyph - 8 * style.text_scale, scale.label, style.text, style.text_scale);
  return colour_bar_width(scale, w, style);
}

}  // namespace surfdiff::render
