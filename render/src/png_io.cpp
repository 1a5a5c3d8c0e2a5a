// PNG reading and writing through libpng's simplified API. Writes go to a temporary file in the same
// folder, renamed into place once complete, so a reader never sees half a picture.
#include <png.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include <unistd.h>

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
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  if (!png_image_write_to_file(&png, temp.c_str(), 0, image.rgba.data(), png_int_32(image.width * 4),
                               nullptr)) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": cannot write PNG: " + png.message);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    std::remove(temp.c_str());
    throw std::runtime_error(path + ": cannot rename the temporary PNG into place");
  }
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
