// PNG reading and writing through libpng's simplified API. Writes go through lucent::AtomicFile, so a
// reader never sees half a picture.
#include <png.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "lucent/atomic_file.hpp"
#include "lucent/render.hpp"

namespace lucent {

void write_png(const std::string& path, const Image& image) {
  if (image.empty() || image.rgba.size() != std::size_t(image.width) * std::size_t(image.height) * 4)
    throw std::runtime_error(path + ": cannot write an empty or malformed image");
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = PNG_FORMAT_RGBA;
  AtomicFile out(path);  // throws AtomicFileError, a std::runtime_error naming the path
  if (!png_image_write_to_stdio(&png, out.stream(), 0, image.rgba.data(), png_int_32(image.width * 4),
                                nullptr))
    throw std::runtime_error(path + ": cannot write PNG: " + png.message);
  out.commit();
}

Image read_png(const std::string& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw std::runtime_error(path + ": cannot read PNG: " + png.message);
  png.format = PNG_FORMAT_RGBA;
  Image image(int(png.width), int(png.height));
  if (!png_image_finish_read(&png, nullptr, image.rgba.data(), png_int_32(png.width * 4), nullptr)) {
    png_image_free(&png);
    throw std::runtime_error(path + ": cannot decode PNG: " + png.message);
  }
  return image;
}

}  // namespace lucent
