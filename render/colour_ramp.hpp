// The colour maps of SPEC §11: white → saturated hue for differences, red–white–blue for φ.
#pragma once

// The colour maps of SPEC §11: a saturation ramp (white → saturated hue) for differences and a
// red–white–blue map for the electrostatic potential, plus the HSV conversions tests use.

#include <cstdint>

#include "render/image.hpp"  // for Rgba

namespace surfdiff::render {

// Linear RGB(A) in [0, 1].
struct Colour {
  float r = 1, g = 1, b = 1, a = 1;
};

struct Hsv {
  float h = 0;  // degrees, [0, 360)
  float s = 0;  // [0, 1]
  float v = 0;  // [0, 1]
};

Hsv to_hsv(const Colour& c);
Colour from_hsv(const Hsv& hsv, float alpha = 1);
Rgba to_rgba(const Colour& c);      // rounds to 8 bits
Colour to_colour(const Rgba& c);

// Difference ramp: value ≤ min is white, ≥ max is the pure hue (saturation 1, value 1), and
// saturation grows linearly in between. NaN values get `missing`.
struct SaturationRamp {
  float min = 0, max = 1;    // attribute units
  float hue_degrees = 0;     // 0 = red
  Colour missing{0.55f, 0.55f, 0.55f, 1};
  float saturation(float value) const;  // in [0, 1]
  Colour operator()(float value) const;
};

// Potential map: −limit is red, 0 white, +limit blue (saturation |φ|/limit, clamped).
struct DivergingRamp {
  float limit = 5;           // kT/e, symmetric clamp (SPEC §11 default ±5 kT/e)
  float negative_hue = 0;    // red
  float positive_hue = 240;  // blue
  Colour missing{0.55f, 0.55f, 0.55f, 1};
  Colour operator()(float value) const;
};

}  // namespace surfdiff::render
