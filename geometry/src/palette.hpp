// Internal: distinct, deterministic translucent colours for objects, parts and faces.
#pragma once

#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace lucent::detail {

/// The k-th colour of a sequence whose hues step by the golden ratio, so that neighbours in the
/// sequence (and any prefix of it) stay far apart on the colour wheel. Pure arithmetic: the same
/// colours on every platform.
inline glm::vec4 palette_color(uint64_t k, float alpha) {
  const double hue = std::fmod(0.13 + double(k % 100003) * 0.6180339887498949, 1.0) * 6.0;
  const double saturation = k % 2 == 0 ? 0.70 : 0.55;
  const double value = k % 3 == 2 ? 0.80 : 0.95;
  const int sector = int(hue);
  const double f = hue - sector;
  const double p = value * (1.0 - saturation), q = value * (1.0 - saturation * f),
               t = value * (1.0 - saturation * (1.0 - f));
  double r = value, g = t, b = p;
  // One line per sector reads as the table it is.
  // clang-format off
  switch (sector % 6) {
    case 0: r = value; g = t; b = p; break;
    case 1: r = q; g = value; b = p; break;
    case 2: r = p; g = value; b = t; break;
    case 3: r = p; g = q; b = value; break;
    case 4: r = t; g = p; b = value; break;
    default: r = value; g = p; b = q; break;
  }
  // clang-format on
  return glm::vec4(float(r), float(g), float(b), alpha);
}

}  // namespace lucent::detail
