// An RGBA8 raster image (top row first) and the flat 2D drawing used by plots and overlays.
#pragma once

#include <cstdint>
#include <vector>

namespace surfdiff::render {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  constexpr bool operator==(const Rgba& o) const { return r == o.r && g == o.g && b == o.b && a == o.a; }
  constexpr bool operator!=(const Rgba& o) const { return !(*this == o); }
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // 4 bytes per pixel, row-major, top row first

  Image() = default;
  Image(int w, int h, Rgba fill = {0, 0, 0, 0});

  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  Rgba at(int x, int y) const;  // (x, y) must be inside
  void set(int x, int y, Rgba c);  // ignored outside
  // Source-over compositing of c onto the pixel (straight, not premultiplied alpha).
  void blend(int x, int y, Rgba c);
  // Blends c over the rectangle [x0, x1) × [y0, y1), clipped to the image.
  void fill_rect(int x0, int y0, int x1, int y1, Rgba c);
  // A one-pixel rectangle outline around [x0, x1) × [y0, y1).
  void frame_rect(int x0, int y0, int x1, int y1, Rgba c);
  // Composites src over this image with its top-left corner at (x, y).
  void draw(const Image& src, int x, int y);
  // The image turned a quarter turn counter-clockwise (for vertical labels).
  Image rotated_ccw() const;
};

}  // namespace surfdiff::render
