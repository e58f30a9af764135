// PNG files for rendered views and plots (libpng): RGBA8, written atomically.
#pragma once

#include <string>

#include "render/image.hpp"  // for Image

namespace surfdiff::render {

// Writes image as an 8-bit RGBA PNG; throws InputError(path, ...) when it cannot.
void write_png(const std::string& path, const Image& image);

// Reads any 8- or 16-bit PNG (grey, palette, RGB, with or without alpha) as RGBA8; throws
// InputError(path, ...) for a missing or malformed file.
Image read_png(const std::string& path);

}  // namespace surfdiff::render
