// Invariant checks shared by every test that builds a BSP: finite values, order validity, area
// conservation across splits, no zero-area fragments, closed inputs staying closed.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "lucent/build.hpp"
#include "lucent/runtime.hpp"
#include "support/data.hpp"

namespace lucent::test {

/// Translucent triangles of a model, in the given triangle-id order, as vertex index triples.
inline std::vector<Triangle> triangles_in_order(const BspModel& m, const std::vector<uint32_t>& order) {
  std::vector<Triangle> out;
  out.reserve(order.size());
  for (uint32_t t : order) out.push_back({m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]});
  return out;
}

/// Exact order violations of `method` on the model for the eye (the model's vertices are exact as
/// given by `points`, e.g. BuildResult::exact_vertices or ExactPoints::from_doubles of a flat model).
inline std::size_t violations(const BspModel& m, const ExactPoints& points, OrderMethod method,
                              const glm::dvec3& eye) {
  View view;
  for (int k = 0; k < 3; ++k) view.eye[k] = eye[k];
  std::vector<uint32_t> order;
  back_to_front_triangles(m, view, method, order);
  return count_order_violations(points, triangles_in_order(m, order), eye).violations;
}

/// Exact points of flat_model(scene): the input doubles, in the order flat_model lays vertices out
/// (translucent objects first, then opaque ones). Its stored floats are only approximations.
inline ExactPoints scene_points(const Scene& scene) {
  std::vector<glm::dvec3> p;
  for (int pass = 0; pass < 2; ++pass)
    for (const Object& o : scene.objects)
      if (o.translucent == (pass == 0)) p.insert(p.end(), o.mesh.positions.begin(), o.mesh.positions.end());
  return ExactPoints::from_doubles(p);
}

/// Eye points for order tests: inside the bounds, around it, far away (1e3 diagonals), and exactly on
/// splitting planes: corners of the input triangles whose planes split the first nodes (input doubles,
/// so exactly on the plane; a rounded constructed vertex would only be within an ulp of it).
inline std::vector<glm::dvec3> test_eyes(const Scene& scene, const BuildResult& r, std::size_t count = 24) {
  const BspModel& m = r.model;
  glm::dvec3 lo(m.bounds_min[0], m.bounds_min[1], m.bounds_min[2]);
  glm::dvec3 hi(m.bounds_max[0], m.bounds_max[1], m.bounds_max[2]);
  glm::dvec3 c = 0.5 * (lo + hi);
  double diag = std::max(glm::length(hi - lo), 1e-30);
  std::vector<std::array<glm::dvec3, 3>> input;  // translucent input triangles by source id
  for (const Object& o : scene.objects)
    if (o.translucent)
      for (const auto& t : o.mesh.triangles)
        input.push_back({o.mesh.positions[t[0]], o.mesh.positions[t[1]], o.mesh.positions[t[2]]});
  std::vector<glm::dvec3> eyes;
  eyes.push_back(c);
  for (std::size_t n = 0; n < m.nodes.size() && eyes.size() < 6; ++n) {
    const BspNode& node = m.nodes[n];
    if (node.triangle_count == 0) continue;
    eyes.push_back(input.at(m.triangle_source[node.first_triangle])[eyes.size() % 3]);
  }
  uint64_t s = 12345;
  auto rnd = [&]() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) / double(1ull << 53);
  };
  while (eyes.size() < count) {
    glm::dvec3 dir(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5);
    if (glm::length(dir) < 1e-3) continue;
    dir = glm::normalize(dir);
    std::size_t kind = eyes.size() % 3;
    if (kind == 0) eyes.push_back(lo + glm::dvec3(rnd(), rnd(), rnd()) * (hi - lo));  // inside
    if (kind == 1) eyes.push_back(c + dir * diag * (0.6 + rnd()));                    // around
    if (kind == 2) eyes.push_back(c + dir * diag * 1e3);                              // far away
  }
  return eyes;
}

/// Bit pattern of a vertex position, to weld by identity (shared vertices are bit-identical).
inline std::array<float, 3> position_key(const BspModel& m, uint32_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}

/// Undirected edges of the translucent triangles (welded by position) used an odd number of times: a
/// triangle with no partner across the edge. (Where two closed surfaces cross, the intersection segment
/// can become an edge of both, used four times.)
inline std::size_t open_edges(const BspModel& m) {
  std::map<std::array<float, 3>, uint32_t> weld;
  auto id = [&](uint32_t v) { return weld.emplace(position_key(m, v), uint32_t(weld.size())).first->second; };
  std::map<std::pair<uint32_t, uint32_t>, int> uses;
  for (uint32_t t = 0; t < m.translucent_triangles; ++t) {
    // A sliver whose float corners coincide covers no pixel and cannot open a crack; it would count
    // its collapsed edge twice more.
    const uint32_t c0 = id(m.indices[3 * t]), c1 = id(m.indices[3 * t + 1]), c2 = id(m.indices[3 * t + 2]);
    if (c0 == c1 || c1 == c2 || c2 == c0) continue;
    for (int k = 0; k < 3; ++k) {
      uint32_t a = id(m.indices[3 * t + k]), b = id(m.indices[3 * t + (k + 1) % 3]);
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::size_t bad = 0;
  for (const auto& [edge, n] : uses) bad += n % 2 != 0;
  return bad;
}

/// Area conservation: the largest ratio, over input triangles, of |input area - summed fragment area|
/// to its tolerance, 1e-9 of the area plus what rounding the fragments' exact vertices to double allows
/// (16 ulps of the coordinates' magnitude times the perimeter; it only matters far from the origin).
/// Splitting itself is exact, so a sound build gives a ratio below 1.
inline double area_error_ratio(const Scene& scene, const BuildResult& r) {
  std::vector<double> input, allowance;
  for (const Object& o : scene.objects) {
    if (!o.translucent) continue;
    for (const auto& t : o.mesh.triangles) {
      const auto& p = o.mesh.positions;
      input.push_back(0.5 * glm::length(glm::cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]])));
      double magnitude = 0.0, perimeter = 0.0;
      for (int k = 0; k < 3; ++k) {
        magnitude = std::max({magnitude, std::fabs(p[t[k]].x), std::fabs(p[t[k]].y), std::fabs(p[t[k]].z)});
        perimeter += glm::length(p[t[(k + 1) % 3]] - p[t[k]]);
      }
      allowance.push_back(16.0 * 2.220446049250313e-16 * magnitude * perimeter);
    }
  }
  std::vector<double> sum(input.size(), 0.0);
  const BspModel& m = r.model;
  for (uint32_t t = 0; t < m.translucent_triangles; ++t) {
    glm::dvec3 a = r.exact_vertices.approx(m.indices[3 * t]),
               b = r.exact_vertices.approx(m.indices[3 * t + 1]),
               c = r.exact_vertices.approx(m.indices[3 * t + 2]);
    sum.at(m.triangle_source[t]) += 0.5 * glm::length(glm::cross(b - a, c - a));
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < input.size(); ++i)
    if (input[i] > 0)
      worst = std::max(worst, std::fabs(sum[i] - input[i]) / (1e-9 * input[i] + allowance[i]));
  return worst;
}

inline std::vector<Triangle> translucent_triangles(const BspModel& m) {
  std::vector<uint32_t> ids(m.translucent_triangles);
  for (uint32_t i = 0; i < m.translucent_triangles; ++i) ids[i] = i;
  return triangles_in_order(m, ids);
}

/// Every vertex, normal and UV finite; every index in range.
inline bool finite_and_in_range(const BspModel& m) {
  for (float x : m.positions)
    if (!std::isfinite(x)) return false;
  for (float x : m.normals)
    if (!std::isfinite(x)) return false;
  for (float x : m.uvs)
    if (!std::isfinite(x)) return false;
  for (uint32_t i : m.indices)
    if (i >= m.vertex_count()) return false;
  return true;
}

/// The BSP order's violations, summed over `eyes` points of test_eyes.
inline std::size_t total_violations(const Scene& scene, const BuildResult& r, std::size_t eyes) {
  std::size_t v = 0;
  for (const glm::dvec3& eye : test_eyes(scene, r, eyes))
    v += violations(r.model, r.exact_vertices, OrderMethod::Bsp, eye);
  return v;
}

}  // namespace lucent::test
