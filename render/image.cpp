#include "render/image.hpp"

#include <algorithm>

namespace surfdiff::render {

Image::Image(int w, int h, Rgba fill) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h) * 4) {
  for (std::size_t i = 0; i < pixels.size(); i += 4) {
    pixels[i] = fill.r;
    pixels[i + 1] = fill.g;
    pixels[i + 2] = fill.b;
    pixels[i + 3] = fill.a;
  }
}

Rgba Image::at(int x, int y) const {
  const std::uint8_t* p = &pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
  return {p[0], p[1], p[2], p[3]};
}

void Image::set(int x, int y, Rgba c) {
  if (!inside(x, y)) return;
  std::uint8_t* p = &pixels[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 4];
  p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = c.a;
}

void Image::blend(int x, int y, Rgba c) {
  if (!inside(x, y) || c.a == 0) return;
  if (c.a == 255) return set(x, y, c);
  const Rgba d = at(x, y);
  // Integer source-over with straight alpha; exact for a = 0 and a = 255.
  const int sa = c.a, da = d.a * (255 - sa) / 255, oa = sa + da;
  auto mix = [&](int s, int t) { return std::uint8_t((s * sa + t * da + oa / 2) / oa); };
  set(x, y, {mix(c.r, d.r), mix(c.g, d.g), mix(c.b, d.b), std::uint8_t(oa)});
}

void Image::fill_rect(int x0, int y0, int x1, int y1, Rgba c) {
  x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width), y1 = std::min(y1, height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) blend(x, y, c);
}

void Image::frame_rect(int x0, int y0, int x1, int y1, Rgba c) {
  fill_rect(x0 - 1, y0 - 1, x1 + 1, y0, c);
  fill_rect(x0 - 1, y1, x1 + 1, y1 + 1, c);
  fill_rect(x0 - 1, y0, x0, y1, c);
  fill_rect(x1, y0, x1 + 1, y1, c);
}

void Image::draw(const Image& src, int x, int y) {
  for (int j = 0; j < src.height; ++j)
    for (int i = 0; i < src.width; ++i) blend(x + i, y + j, src.at(i, j));
}

Image Image::rotated_ccw() const {
  Image out(height, width);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out.set(y, width - 1 - x, at(x, y));
  return out;
}

}  // namespace surfdiff::render
