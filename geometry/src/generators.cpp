// generate_scene: small procedural scenes that each break one assumption of the cheap sorts.
//
//   pinwheel       three tilted strips that overlap cyclically seen from +Z (A over B over C over A):
//                  no order of whole quads is correct (the classic figure from the lecture notes)
//   crossing       two quads that cut through each other: no order of whole quads exists at all
//   nested-shells  concentric spheres with one common centroid: centroid sorting has no information
//                  ("noise": each vertex jittered, which makes them bumpy and no longer convex)
//   soup           seeded random triangles in a box: many crossings, for speed and stress tests
//   stack          parallel layers in z = const planes, submitted front to back for a +Z eye: depth
//                  complexity equal to the layer count, and the worst case for unsorted drawing
//   knot           a closed tube around a (2, 3) torus knot (a trefoil) whose cross-section is a star
//                  of twisting folds: one closed, non-convex object that overlaps itself in every
//                  projection, at any size (2 x segments x sides triangles), for the scaling bench
//
// Output depends only on the parameters: the random numbers come from splitmix64 (Steele, Lea and Flood
// 2014) and are turned into doubles by hand, since std distributions differ between standard libraries.
#include <cmath>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "lucent/geometry.hpp"
#include "palette.hpp"

namespace lucent {
namespace {

using json = nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1), 53 bits

 private:
  uint64_t state_;
};

// Reads named parameters with defaults and ranges; whatever is left unread is an unknown parameter.
class Params {
 public:
  Params(const std::string& generator, const std::string& text) : generator_(generator) {
    try {
      json_ = json::parse(text.empty() ? std::string("{}") : text);
    } catch (const json::exception& e) {
      fail("params", std::string("invalid JSON: ") + e.what());
    }
    if (!json_.is_object()) fail("params", "expected a JSON object");
  }

  double number(const std::string& name, double fallback, double min, double max) {
    used_.insert(name);
    if (!json_.contains(name)) return fallback;
    const json& v = json_[name];
    if (!v.is_number() || !(v.get<double>() >= min && v.get<double>() <= max))
      fail(name, "expected a number in [" + format(min) + ", " + format(max) + "]");
    return v.get<double>();
  }

  int64_t integer(const std::string& name, int64_t fallback, int64_t min, int64_t max) {
    used_.insert(name);
    if (!json_.contains(name)) return fallback;
    const json& v = json_[name];
    if (!v.is_number_integer() || v.get<int64_t>() < min || v.get<int64_t>() > max)
      fail(name, "expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    return v.get<int64_t>();
  }

  void reject_unknown() const {
    for (const auto& item : json_.items())
      if (!used_.count(item.key())) {
        std::string known;
        for (const std::string& k : used_) known += (known.empty() ? "" : ", ") + k;
        fail(item.key(), "unknown parameter (expected " + known + ")");
      }
  }

  [[noreturn]] void fail(const std::string& element, const std::string& problem) const {
    throw InputError(generator_ + ": " + element + ": " + problem);
  }

 private:
  static std::string format(double v) {
    std::string s = std::to_string(v);
    while (s.size() > 1 && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
  }

  std::string generator_;
  json json_;
  std::set<std::string> used_;
};

Object make_object(const std::string& name, uint64_t color_index) {
  Object o;
  o.name = name;
  o.material.base_rgba = detail::palette_color(color_index, 0.5f);
  return o;
}

// A planar quad as two triangles with the face normal at every corner; corners counter-clockwise.
void add_quad(Mesh& mesh, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
              const glm::dvec3& d) {
  const uint32_t base = uint32_t(mesh.positions.size());
  const glm::vec3 n(glm::normalize(glm::cross(b - a, c - a)));
  for (const glm::dvec3& p : {a, b, c, d}) {
    mesh.positions.push_back(p);
    mesh.normals.push_back(n);
  }
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
}

Camera camera(const std::string& name, glm::dvec3 eye, glm::dvec3 target, glm::dvec3 up, double fov = 45.0) {
  Camera c;
  c.name = name;
  c.eye = eye;
  c.target = target;
  c.up = up;
  c.fov_deg = fov;
  return c;
}

// Side k of an equilateral triangle around the origin (inradius r), traversed counter-clockwise seen
// from +Z, carries strip k; z rises along the traversal. Where side k ends and side k+1 starts the two
// strips cross, strip k high (z = tilt * a) and strip k+1 low (z = -tilt * a): so from +Z strip 0 covers
// strip 1, 1 covers 2 and 2 covers 0. They never touch: the z gap at a crossing is 2 * tilt * (a - delta)
// with delta = (sqrt(3)/2) * width the half-extent of the crossing along a strip, positive while
// width < 2 * radius.
Scene pinwheel(Params& p) {
  const double r = p.number("radius", 1.0, 1e-6, 1e6);
  const double width = p.number("width", 0.6 * r, 1e-9, 1e6);
  const double tilt = p.number("tilt", 0.25, 1e-3, 10.0);
  p.reject_unknown();
  if (width >= 1.5 * r)
    p.fail("width", "must be less than 1.5 * radius, or the strips stop overlapping cyclically");
  const double a = r * std::sqrt(3.0);  // half the side length of the triangle
  const double half_length = a + width;
  Scene scene;
  const char* const names[3] = {"A", "B", "C"};
  for (int k = 0; k < 3; ++k) {
    const double theta = 2.0 * kPi * k / 3.0;
    const glm::dvec3 d(std::cos(theta), std::sin(theta), 0.0);
    const glm::dvec3 n(d.y, -d.x, 0.0);  // outward normal of a counter-clockwise side
    auto at = [&](double t, double u) { return r * n + t * d + u * n + glm::dvec3(0.0, 0.0, tilt * t); };
    Object o = make_object(names[k], uint64_t(k));
    const double h = 0.5 * width;
    add_quad(o.mesh, at(-half_length, h), at(half_length, h), at(half_length, -h), at(-half_length, -h));
    scene.objects.push_back(std::move(o));
  }
  const double extent = half_length + r;
  scene.cameras.push_back(camera("top", {0.0, 0.0, 3.0 * extent}, {0.0, 0.0, 0.0}, {0.0, 1.0, 0.0}));
  scene.cameras.push_back(
      camera("oblique", {1.1 * extent, -1.7 * extent, 2.1 * extent}, {0, 0, 0}, {0, 0, 1}));
  return scene;
}

// Two squares through the origin, tilted about the Y axis by +-angle/2: they cut each other along Y.
Scene crossing(Params& p) {
  const double size = p.number("size", 1.0, 1e-6, 1e6);
  const double angle = p.number("angle", 40.0, 1.0, 179.0);
  p.reject_unknown();
  const double c = std::cos(glm::radians(0.5 * angle)), s = std::sin(glm::radians(0.5 * angle));
  Scene scene;
  for (int k = 0; k < 2; ++k) {
    const double sign = k == 0 ? 1.0 : -1.0;
    const double half_y = k == 0 ? size : 0.8 * size;  // different outlines, so both stay visible
    auto at = [&](double x, double y) { return glm::dvec3(x * c, y, sign * x * s); };
    Object o = make_object(k == 0 ? "A" : "B", uint64_t(k));
    add_quad(o.mesh, at(-size, -half_y), at(size, -half_y), at(size, half_y), at(-size, half_y));
    scene.objects.push_back(std::move(o));
  }
  scene.cameras.push_back(camera("front", {0.0, 0.0, 4.0 * size}, {0, 0, 0}, {0, 1, 0}));
  scene.cameras.push_back(camera("oblique", {2.3 * size, 1.4 * size, 3.1 * size}, {0, 0, 0}, {0, 1, 0}));
  return scene;
}

// UV spheres about the Z axis. Vertex (ring j, column k) and (rings - j, k + segments/2) are exact
// negatives of each other, so every shell is point-symmetric about the origin and all centroids agree.
Scene nested_shells(Params& p) {
  const int64_t shells = p.integer("shells", 3, 1, 1000);
  const int64_t segments = p.integer("segments", 24, 4, 4096);
  const double radius = p.number("radius", 1.0, 1e-6, 1e6);
  // Each vertex moved by noise r (u - 1/2, v - 1/2, w - 1/2), r its shell's radius and u, v, w uniform in
  // [0, 1): a bumpy shell, convex no more, with no plane of symmetry left exact (0: exact spheres). Below
  // 1 / (2 shells) no vertex reaches the radius of another shell's.
  const double noise = p.number("noise", 0.0, 0.0, 0.5);
  const int64_t seed =
      p.integer("seed", 1, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max());
  p.reject_unknown();
  if (segments % 2 != 0) p.fail("segments", "must be even (the shells are built point-symmetric)");
  if (noise >= 0.5 / double(shells))
    p.fail("noise", "must be below 1 / (2 shells), or the shells would cross");
  // Each shell has segments^2 triangles: bound the total like soup's n, before allocating anything.
  if (shells * segments * segments > 10000000)
    p.fail("segments", "shells x segments^2 = " + std::to_string(shells * segments * segments) +
                           " triangles, more than the limit of 10000000");
  const int64_t rings = segments / 2;  // latitude bands
  const int64_t half = segments / 2;
  // Unit directions of the ring vertices, mirrored for the southern half and the far columns.
  std::vector<glm::dvec3> dirs;  // (rings - 1) * segments, ring-major
  for (int64_t j = 1; j < rings; ++j)
    for (int64_t k = 0; k < segments; ++k) {
      const int64_t jj = 2 * j > rings ? rings - j : j;
      const int64_t kk = k >= half ? k - half : k;
      const double phi = kPi * double(jj) / double(rings), theta = 2.0 * kPi * double(kk) / double(segments);
      glm::dvec3 v(std::sin(phi) * std::cos(theta), std::sin(phi) * std::sin(theta), std::cos(phi));
      if (2 * j > rings) v.z = -v.z;
      if (k >= half) v.x = -v.x, v.y = -v.y;
      if (2 * j == rings) v.z = 0.0;  // the equator
      dirs.push_back(v);
    }
  Scene scene;
  SplitMix64 rng{static_cast<uint64_t>(seed)};
  auto bumped = [&](const glm::dvec3& at, double r) {
    if (noise == 0) return at;
    const double x = rng.uniform() - 0.5, y = rng.uniform() - 0.5, z = rng.uniform() - 0.5;
    return at + noise * r * glm::dvec3(x, y, z);
  };
  for (int64_t i = 0; i < shells; ++i) {
    const double r = radius * double(i + 1) / double(shells);
    Object o = make_object("shell" + std::to_string(i), uint64_t(i));
    Mesh& m = o.mesh;
    m.positions.push_back(bumped({0.0, 0.0, r}, r));
    m.normals.push_back({0.0f, 0.0f, 1.0f});
    for (const glm::dvec3& d : dirs) {
      m.positions.push_back(bumped(r * d, r));
      m.normals.push_back(glm::vec3(d));
    }
    m.positions.push_back(bumped({0.0, 0.0, -r}, r));
    m.normals.push_back({0.0f, 0.0f, -1.0f});
    const uint32_t south = uint32_t(m.positions.size() - 1);
    auto vid = [&](int64_t j, int64_t k) { return uint32_t(1 + (j - 1) * segments + (k % segments)); };
    for (int64_t k = 0; k < segments; ++k) m.triangles.push_back({0u, vid(1, k), vid(1, k + 1)});
    for (int64_t j = 1; j + 1 < rings; ++j)
      for (int64_t k = 0; k < segments; ++k) {
        const uint32_t a = vid(j, k), b = vid(j, k + 1), c = vid(j + 1, k + 1), d = vid(j + 1, k);
        m.triangles.push_back({d, c, b});
        m.triangles.push_back({d, b, a});
      }
    for (int64_t k = 0; k < segments; ++k)
      m.triangles.push_back({south, vid(rings - 1, k + 1), vid(rings - 1, k)});
    scene.objects.push_back(std::move(o));
  }
  Bounds b{glm::dvec3(-radius), glm::dvec3(radius)};
  scene.cameras = default_cameras(b);
  // Inside the innermost shell, off centre: every shell surrounds the eye.
  const double inner = radius / double(shells);
  scene.cameras.push_back(camera("inside", {0.21 * inner, -0.13 * inner, 0.17 * inner},
                                 {radius, 0.3 * radius, 0.0}, {0, 0, 1}, 90.0));
  return scene;
}

Scene soup(Params& p) {
  const int64_t n = p.integer("n", 100, 1, 10000000);
  const int64_t seed =
      p.integer("seed", 1, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max());
  const double size = p.number("size", 1.0, 1e-6, 1e6);
  const double triangle_size = p.number("triangle_size", 0.25, 1e-6, 10.0);
  p.reject_unknown();
  SplitMix64 rng{static_cast<uint64_t>(seed)};
  Scene scene;
  Object o = make_object("soup", 0);
  o.material.base_rgba = glm::vec4(1.0f);  // the vertex colours carry colour and alpha
  Mesh& m = o.mesh;
  m.positions.reserve(std::size_t(3 * n));
  m.colors.reserve(std::size_t(3 * n));
  const double spread = triangle_size * size;
  for (int64_t t = 0; t < n; ++t) {
    const glm::dvec3 center(size * (rng.uniform() - 0.5), size * (rng.uniform() - 0.5),
                            size * (rng.uniform() - 0.5));
    const uint32_t base = uint32_t(m.positions.size());
    const glm::vec4 color = detail::palette_color(uint64_t(t), 0.5f);
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 offset(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      m.positions.push_back(center + spread * offset);
      m.colors.push_back(color);
    }
    m.triangles.push_back({base, base + 1, base + 2});
  }
  scene.objects.push_back(std::move(o));
  const double h = 0.5 * size * (1.0 + triangle_size);
  scene.cameras = default_cameras(Bounds{glm::dvec3(-h), glm::dvec3(h)});
  return scene;
}

Scene stack(Params& p) {
  const int64_t layers = p.integer("layers", 8, 1, 100000);
  const double size = p.number("size", 1.0, 1e-6, 1e6);
  const double spacing = p.number("spacing", 0.1, 1e-9, 1e6);
  p.reject_unknown();
  Scene scene;
  const double h = 0.5 * size;
  for (int64_t i = 0; i < layers; ++i) {
    // Layer 0 is the highest: submission order is front to back for an eye above the stack.
    const double z = (0.5 * double(layers - 1) - double(i)) * spacing;
    Object o = make_object("layer" + std::to_string(i), uint64_t(i));
    add_quad(o.mesh, {-h, -h, z}, {h, -h, z}, {h, h, z}, {-h, h, z});
    scene.objects.push_back(std::move(o));
  }
  const double depth = double(layers - 1) * spacing;
  scene.cameras.push_back(
      camera("top", {0.07 * size, 0.05 * size, 0.5 * depth + 2.5 * size}, {0, 0, 0}, {0, 1, 0}));
  const double zh = 0.5 * depth;
  std::vector<Camera> more = default_cameras(Bounds{glm::dvec3(-h, -h, -zh), glm::dvec3(h, h, zh)});
  scene.cameras.insert(scene.cameras.end(), more.begin(), more.end());
  return scene;
}

Scene knot(Params& p) {
  const int64_t segments = p.integer("segments", 200, 8, 10000000);  // along the knot
  const int64_t sides = p.integer("sides", 16, 3, 100000);           // around the tube
  const int64_t folds = p.integer("folds", 5, 0, 1000);  // ridges of the cross-section (0: a round tube)
  const double fold_depth = p.number("fold_depth", 0.35, 0.0, 0.9);  // relative to the tube radius
  p.reject_unknown();
  if (segments * sides > 5000000)
    p.fail("segments", "2 x segments x sides = " + std::to_string(2 * segments * sides) +
                           " triangles, more than the limit of 10000000");
  // The centre line c(t) = ((2 + cos 3t) cos 2t, (2 + cos 3t) sin 2t, sin 3t): its strands stay more
  // than 0.7 apart, and its tangent always turns about z (|dc/dt| in the xy plane >= 2), so z x tangent
  // gives a frame that closes up with the curve. The tube radius, at most 0.2 (1 + fold_depth) < 0.38,
  // keeps strands apart; the folds twist three times along the knot.
  constexpr double kTube = 0.2;
  const auto centre = [](double t) {
    const double r = 2.0 + std::cos(3.0 * t);
    return glm::dvec3(r * std::cos(2.0 * t), r * std::sin(2.0 * t), std::sin(3.0 * t));
  };
  const auto tangent = [](double t) {
    const double r = 2.0 + std::cos(3.0 * t), dr = -3.0 * std::sin(3.0 * t);
    return glm::dvec3(dr * std::cos(2.0 * t) - 2.0 * r * std::sin(2.0 * t),
                      dr * std::sin(2.0 * t) + 2.0 * r * std::cos(2.0 * t), 3.0 * std::cos(3.0 * t));
  };
  Object o = make_object("knot", 0);
  Mesh& m = o.mesh;
  m.positions.reserve(std::size_t(segments * sides));
  for (int64_t i = 0; i < segments; ++i) {
    const double t = 2.0 * kPi * double(i) / double(segments);
    const glm::dvec3 c = centre(t), d = glm::normalize(tangent(t));
    const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(0.0, 0.0, 1.0), d));
    const glm::dvec3 b = glm::cross(d, n);
    for (int64_t j = 0; j < sides; ++j) {
      const double v = 2.0 * kPi * double(j) / double(sides);
      const double radius = kTube * (1.0 + fold_depth * std::sin(double(folds) * v + 3.0 * t));
      m.positions.push_back(c + radius * (std::cos(v) * n + std::sin(v) * b));
    }
  }
  // Quads (i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j), both indices wrapping: closed, outward.
  m.triangles.reserve(std::size_t(2 * segments * sides));
  const auto vid = [&](int64_t i, int64_t j) { return uint32_t((i % segments) * sides + j % sides); };
  for (int64_t i = 0; i < segments; ++i)
    for (int64_t j = 0; j < sides; ++j) {
      const uint32_t a = vid(i, j), b = vid(i, j + 1), c = vid(i + 1, j + 1), d = vid(i + 1, j);
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  Scene scene;
  scene.objects.push_back(std::move(o));
  const double tube = kTube * (1.0 + fold_depth);
  scene.cameras = default_cameras(Bounds{glm::dvec3(-3.0 - tube, -3.0 - tube, -1.0 - tube),
                                         glm::dvec3(3.0 + tube, 3.0 + tube, 1.0 + tube)});
  return scene;
}

}  // namespace

Scene generate_scene(const std::string& generator, const std::string& params_json) {
  Params params(generator, params_json);
  Scene scene;
  if (generator == "pinwheel")
    scene = pinwheel(params);
  else if (generator == "crossing")
    scene = crossing(params);
  else if (generator == "nested-shells")
    scene = nested_shells(params);
  else if (generator == "soup")
    scene = soup(params);
  else if (generator == "stack")
    scene = stack(params);
  else if (generator == "knot")
    scene = knot(params);
  else
    throw InputError(generator +
                     ": unknown generator (expected pinwheel, crossing, nested-shells, soup, stack, knot)");
  scene.source = generator;
  validate_scene(scene);
  return scene;
}

}  // namespace lucent
