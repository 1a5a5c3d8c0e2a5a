// Depth complexity on the CPU: a small software rasteriser, independent of GL, so tests can check the
// number of peel passes. Triangles are projected with the renderer's matrices (in double), clipped to
// the near and far planes in clip space, and sampled at pixel centres with a top-left fill rule, so a
// pixel on an edge shared by two triangles counts once.
#include <algorithm>
#include <cmath>
#include <limits>

#include "frame.hpp"

namespace lucent {

namespace {

using detail::edge_function;
using detail::owns_edge;
using detail::ScreenVertex;

// Sutherland-Hodgman against one clip-space plane dot(plane, p) >= 0.
void clip_polygon(std::vector<glm::dvec4>& poly, const glm::dvec4& plane, std::vector<glm::dvec4>& scratch) {
  scratch.clear();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const glm::dvec4& a = poly[i];
    const glm::dvec4& b = poly[(i + 1) % poly.size()];
    const double da = glm::dot(plane, a), db = glm::dot(plane, b);
    if (da >= 0) scratch.push_back(a);
    if ((da >= 0) != (db >= 0)) scratch.push_back(a + (b - a) * (da / (da - db)));
  }
  poly.swap(scratch);
}

template <class Visit>
void rasterise(ScreenVertex a, ScreenVertex b, ScreenVertex c, int width, int height, Visit visit) {
  double area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (area == 0) return;
  if (area < 0) {
    std::swap(b, c);
    area = -area;
  }
  const int x0 = std::max(0, int(std::floor(std::min({a.x, b.x, c.x}) - 0.5)));
  const int x1 = std::min(width - 1, int(std::ceil(std::max({a.x, b.x, c.x}) - 0.5)));
  const int y0 = std::max(0, int(std::floor(std::min({a.y, b.y, c.y}) - 0.5)));
  const int y1 = std::min(height - 1, int(std::ceil(std::max({a.y, b.y, c.y}) - 0.5)));
  const bool own_ab = owns_edge(a, b), own_bc = owns_edge(b, c), own_ca = owns_edge(c, a);
  for (int y = y0; y <= y1; ++y) {
    const double sy = y + 0.5;
    for (int x = x0; x <= x1; ++x) {
      const double sx = x + 0.5;
      const double w0 = edge_function(b, c, sx, sy), w1 = edge_function(c, a, sx, sy),
                   w2 = edge_function(a, b, sx, sy);
      if (w0 < 0 || w1 < 0 || w2 < 0) continue;
      if ((w0 == 0 && !own_bc) || (w1 == 0 && !own_ca) || (w2 == 0 && !own_ab)) continue;
      visit(x, y, (w0 * a.z + w1 * b.z + w2 * c.z) / area);
    }
  }
}

}  // namespace

int depth_complexity(const BspModel& model, const Camera& camera, const RenderSettings& settings,
                     std::vector<uint32_t>* per_pixel) {
  const int width = settings.width, height = settings.height;
  const detail::FrameTransform frame = detail::frame_transform(model, camera, width, height);
  const std::size_t pixels = std::size_t(width) * std::size_t(height);
  std::vector<double> opaque_depth(pixels, 1.0);
  std::vector<uint32_t> count(pixels, 0);

  std::vector<glm::dvec4> poly, scratch;
  std::vector<ScreenVertex> screen;
  auto project = [&](std::size_t t) {
    poly.clear();
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = model.indices[3 * t + k];
      const glm::dvec4 p(model.positions[3 * v], model.positions[3 * v + 1], model.positions[3 * v + 2], 1.0);
      poly.push_back(frame.view_projection * p);
    }
    clip_polygon(poly, glm::dvec4(0, 0, 1, 1), scratch);                      // near: z >= -w
    if (!poly.empty()) clip_polygon(poly, glm::dvec4(0, 0, -1, 1), scratch);  // far: z <= w
    screen.clear();
    for (const glm::dvec4& c : poly) {
      if (!(c.w > 0)) continue;
      screen.push_back(
          {(c.x / c.w * 0.5 + 0.5) * width, (c.y / c.w * 0.5 + 0.5) * height, c.z / c.w * 0.5 + 0.5});
    }
  };

  const std::size_t triangles = model.triangle_count();
  for (std::size_t t = model.translucent_triangles; t < triangles; ++t) {
    project(t);
    for (std::size_t i = 1; i + 1 < screen.size(); ++i)
      rasterise(screen[0], screen[i], screen[i + 1], width, height, [&](int x, int y, double z) {
        double& d = opaque_depth[std::size_t(y) * std::size_t(width) + std::size_t(x)];
        d = std::min(d, z);
      });
  }
  for (std::size_t t = 0; t < model.translucent_triangles; ++t) {
    project(t);
    for (std::size_t i = 1; i + 1 < screen.size(); ++i)
      rasterise(screen[0], screen[i], screen[i + 1], width, height, [&](int x, int y, double z) {
        const std::size_t p = std::size_t(y) * std::size_t(width) + std::size_t(x);
        if (z < opaque_depth[p]) ++count[p];
      });
  }

  int max_count = 0;
  for (uint32_t c : count) max_count = std::max(max_count, int(c));
  if (per_pixel) {
    per_pixel->assign(pixels, 0);
    for (int y = 0; y < height; ++y)
      std::copy(count.begin() + std::ptrdiff_t(y) * width, count.begin() + std::ptrdiff_t(y + 1) * width,
                per_pixel->begin() + std::ptrdiff_t(height - 1 - y) * width);
  }
  return max_count;
}

}  // namespace lucent
