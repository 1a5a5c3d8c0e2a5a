// Image metrics and the diff heat map: the numbers and the picture of how far two renders differ.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "lucent/render.hpp"

namespace lucent {

namespace {

void require_same_size(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.rgba.size() != b.rgba.size() ||
      a.rgba.size() != std::size_t(a.width) * std::size_t(a.height) * 4)
    throw std::invalid_argument("images differ in size: " + std::to_string(a.width) + "x" +
                                std::to_string(a.height) + " and " + std::to_string(b.width) + "x" +
                                std::to_string(b.height));
}

int pixel_max_diff(const uint8_t* p, const uint8_t* q) {
  int d = 0;
  for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(int(p[c]) - int(q[c])));
  return d;
}

}  // namespace

ImageMetrics compare_images(const Image& a, const Image& b) {
  require_same_size(a, b);
  ImageMetrics m;
  const std::size_t pixels = std::size_t(a.width) * std::size_t(a.height);
  if (pixels == 0) return m;
  uint64_t sum_sq = 0, gt1 = 0, gt2 = 0, gt8 = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    const uint8_t* p = &a.rgba[4 * i];
    const uint8_t* q = &b.rgba[4 * i];
    for (int c = 0; c < 4; ++c) {
      const int d = int(p[c]) - int(q[c]);
      sum_sq += uint64_t(d * d);
    }
    const int d = pixel_max_diff(p, q);
    m.max_abs = std::max(m.max_abs, d);
    gt1 += d > 1;
    gt2 += d > 2;
    gt8 += d > 8;
  }
  m.rmse = std::sqrt(double(sum_sq) / double(pixels * 4));
  m.psnr = sum_sq == 0 ? std::numeric_limits<double>::infinity() : 20.0 * std::log10(255.0 / m.rmse);
  m.frac_gt1 = double(gt1) / double(pixels);
  m.frac_gt2 = double(gt2) / double(pixels);
  m.frac_gt8 = double(gt8) / double(pixels);
  return m;
}

Image diff_heat_map(const Image& a, const Image& b) {
  require_same_size(a, b);
  Image out(a.width, a.height);
  const std::size_t pixels = std::size_t(a.width) * std::size_t(a.height);
  for (std::size_t i = 0; i < pixels; ++i) {
    const int d = pixel_max_diff(&a.rgba[4 * i], &b.rgba[4 * i]);
    uint8_t* o = &out.rgba[4 * i];
    double r = 0, g = 0, bl = 0;
    if (d >= 1 && d <= 2) {
      bl = 128;  // rounding-level noise: visible, but quiet
    } else if (d > 2) {
      // Logarithmic in d so that both 3 and 255 read: green -> yellow -> red -> white.
      const double t = std::log(double(d) / 3.0) / std::log(255.0 / 3.0) * 3.0;
      if (t < 1) {
        r = 255 * t;
        g = 255;
      } else if (t < 2) {
        r = 255;
        g = 255 * (2 - t);
      } else {
        r = 255;
        g = bl = 255 * std::min(1.0, t - 2);
      }
    }
    o[0] = uint8_t(std::lround(r));
    o[1] = uint8_t(std::lround(g));
    o[2] = uint8_t(std::lround(bl));
    o[3] = 255;
  }
  return out;
}

}  // namespace lucent
