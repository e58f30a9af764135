// A colour scale (ramp, range, label with units) and its colour bar with tick labels.
#pragma once

// A colour scale (ramp + range + label with units) and its colour bar with tick labels, drawn
// into an Image: beside the 3D view and the matrix plot.

#include <string>
#include <vector>

#include "render/colour_ramp.hpp"  // for SaturationRamp, DivergingRamp, Colour
#include "render/image.hpp"        // for Image, Rgba

namespace surfdiff::render {

struct ColourScale {
  std::string label;      // e.g. "d_phi [kT/e]"
  bool diverging = false;  // true: red–white–blue over [−limit, +limit]; false: saturation ramp
  SaturationRamp saturation;
  DivergingRamp potential;
  float min() const { return diverging ? -potential.limit : saturation.min; }
  float max() const { return diverging ? potential.limit : saturation.max; }
  Colour operator()(float value) const { return diverging ? potential(value) : saturation(value); }
};

// About `count` round tick values (1, 2 or 5 × 10^k apart) within [lo, hi], ends included
// when they are round.
std::vector<double> nice_ticks(double lo, double hi, int count = 5);
// Shortest of %.3g-style text for a tick ("0", "2.5", "1e-03" -> "0.001").
std::string tick_text(double value);

struct ColourBarStyle {
  Rgba text{0, 0, 0, 255};
  int text_scale = 1;
  int tick_length = 4;  // pixels
};

// The bar occupies [x, x + w) × [y, y + h): max at the top, min at the bottom; tick labels go
// right of it and the label above it. Returns the total width used (bar + labels).
int draw_colour_bar(Image& image, int x, int y, int w, int h, const ColourScale& scale,
                    const ColourBarStyle& style = {});
// Width draw_colour_bar needs for a bar of width w.
int colour_bar_width(const ColourScale& scale, int w, const ColourBarStyle& style = {});

}  // namespace surfdiff::render
