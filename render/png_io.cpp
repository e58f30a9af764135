#include "render/png_io.hpp"

#include <png.h>

#include <cstring>
#include <vector>

#include "nodes/atomic_file.hpp"
#include "nodes/error.hpp"

namespace surfdiff::render {

void write_png(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0) throw InputError(path, "cannot write an empty image");
  png_image info;
  std::memset(&info, 0, sizeof info);
  info.version = PNG_IMAGE_VERSION;
  info.width = png_uint_32(image.width);
  info.height = png_uint_32(image.height);
  info.format = PNG_FORMAT_RGBA;
  png_alloc_size_t bytes = 0;
  const png_int_32 stride = png_int_32(image.width) * 4;
  if (!png_image_write_to_memory(&info, nullptr, &bytes, 0, image.pixels.data(), stride, nullptr))
    throw InputError(path, std::string("cannot encode PNG: ") + info.message);
  std::vector<char> buffer(bytes);
  if (!png_image_write_to_memory(&info, buffer.data(), &bytes, 0, image.pixels.data(), stride, nullptr))
    throw InputError(path, std::string("cannot encode PNG: ") + info.message);
  AtomicFile out(path);
  out.stream().write(buffer.data(), std::streamsize(bytes));
  out.commit();
}

Image read_png(const std::string& path) {
  png_image info;
  std::memset(&info, 0, sizeof info);
  info.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&info, path.c_str()))
    throw InputError(path, std::string("cannot read PNG: ") + info.message);
  info.format = PNG_FORMAT_RGBA;
  Image image(int(info.width), int(info.height));
  if (!png_image_finish_read(&info, nullptr, image.pixels.data(), png_int_32(info.width) * 4, nullptr)) {
    png_image_free(&info);
    throw InputError(path, std::string("cannot decode PNG: ") + info.message);
  }
  return image;
}

}  // namespace surfdiff::render
