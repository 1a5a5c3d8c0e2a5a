// robustness_cases.cpp — the cases of the robustness suite and the measurement of one build.
//
// The configurations are the ones the literature on robust geometric computing keeps returning to
// (Kettner et al., "Classroom examples of robustness problems in geometric computations", 2008; CGAL's
// clip tests): scale and translation, which break fixed absolute tolerances; near-coplanar and coplanar
// triangles, where rounded side tests flip; slivers, whose planes are badly conditioned; planes through
// vertices and along edges, where the exact answer is zero and a rounded one is a coin toss; and
// degenerate input. Each build is checked with the exact order checker against the exact input (for the
// inexact kernels, against their own fragments' double vertices taken exactly) and, through the
// rasteriser, for coverage defects against the unsplit input.
#include "robustness_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <new>
#include <stdexcept>
#include <type_traits>

#include "lucent/render.hpp"
#include "support/invariants.hpp"
#include "support/scenes.hpp"

namespace lucent::robustness {
namespace {

using test::triangle_object;

// Deterministic pseudo-random numbers (splitmix64), the same on every machine.
struct Random {
  uint64_t state;
  explicit Random(uint64_t seed) : state(seed) {}
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return double(next() >> 11) / double(1ull << 53); }  // [0, 1)
  double symmetric() { return 2.0 * uniform() - 1.0; }                    // [-1, 1)
  glm::dvec3 direction() {
    for (;;) {
      const glm::dvec3 d(symmetric(), symmetric(), symmetric());
      const double l = glm::length(d);
      if (l > 0.1 && l <= 1.0) return d / l;
    }
  }
};

void copy_text(char* out, std::size_t size, const std::string& text) {
  std::snprintf(out, size, "%s", text.c_str());
}

// ---- scenes -------------------------------------------------------------------------------------

Scene with_source(Scene s, const std::string& source) {
  s.source = source;
  return s;
}

Scene generated(const std::string& generator, const std::string& params) {
  return generate_scene(generator, params);
}

// Two triangles crossing at dihedral angle `angle` along the line y = 0.5 (Stability test's pair).
Scene near_coplanar_pair(double angle) {
  Scene s;
  const double t = std::tan(angle);
  s.objects.push_back(triangle_object("flat", {-1, -1, 0}, {1, -1, 0}, {0, 1, 0}));
  s.objects.push_back(triangle_object("tilted", {-1, 0.5, -t}, {1, 0.5, t}, {0, -0.9, t}));
  return s;
}

// `n` large triangles z = a x + b y + c with |a|, |b|, |c| <= angle: all within `angle` of z = 0 and of
// each other, crossing pairwise along lines spread over the square.
Scene near_coplanar_fan(int n, double angle) {
  Scene s;
  Random rng(0xfa11);
  for (int i = 0; i < n; ++i) {
    const double a = angle * rng.symmetric(), b = angle * rng.symmetric(), c = angle * rng.symmetric();
    auto z = [&](double x, double y) { return a * x + b * y + c; };
    const double phase = 2.0 * 3.141592653589793 * rng.uniform();
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k) {
      const double x = 1.5 * std::cos(phase + 2.0944 * k), y = 1.5 * std::sin(phase + 2.0944 * k);
      p[k] = {x, y, z(x, y)};
    }
    s.objects.push_back(triangle_object("fan" + std::to_string(i), p[0], p[1], p[2]));
  }
  return s;
}

// Overlapping triangles in the plane z = 0, crossed by three tilted ones.
Scene coplanar_overlap(int n) {
  Scene s;
  Random rng(0xc0f1 + uint64_t(n));
  for (int i = 0; i < n; ++i) {
    if (n <= 12) {  // the Stability test's stack: shifted copies of one triangle
      const double d = 0.05 * i;
      s.objects.push_back(
          triangle_object("t" + std::to_string(i), {-1 + d, -1, 0}, {1, -1 + d, 0}, {0, 1 - d, 0}));
      continue;
    }
    glm::dvec3 p[3];
    for (auto& q : p) q = {rng.symmetric(), rng.symmetric(), 0.0};
    if (is_degenerate_triangle(p[0], p[1], p[2])) continue;
    s.objects.push_back(triangle_object("t" + std::to_string(i), p[0], p[1], p[2]));
  }
  s.objects.push_back(triangle_object("crossing", {-1, 0, -1}, {1, 0, -1}, {0, 0, 1}));
  s.objects.push_back(triangle_object("crossing2", {-1, -1, -0.5}, {1, 1, -0.5}, {0.2, -0.1, 0.7}));
  s.objects.push_back(triangle_object("grazing", {-1, 1, -1e-3}, {1, 0.5, 1e-3}, {-0.5, -1, 1e-3}));
  return s;
}

// Slivers of length 2 and width 2 / aspect, stacked closer than their width so that they overlap and
// cross each other (alternating tilt), and a wall crossing all of them.
Scene slivers(double aspect) {
  Scene s;
  const double w = 2.0 / aspect;
  for (int i = 0; i < 8; ++i) {
    const double z = 0.1 * i - 0.35, y = 0.5 * w * i;
    s.objects.push_back(
        triangle_object("sliver" + std::to_string(i), {-1, y, z}, {1, y + 0.05 * w, -z}, {0, y + w, 0.0}));
  }
  s.objects.push_back(triangle_object("wall", {0.1, -1, -1}, {0.1, 1, -1}, {0.1, 0, 1}));
  return s;
}

// Triangles that share an edge, share a vertex, and lie in a plane through another's interior (the
// Stability test's scene), plus a splitter through a vertex of the base and across its opposite edge.
Scene touching() {
  Scene s;
  s.objects.push_back(triangle_object("base", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  s.objects.push_back(triangle_object("edge", {0, 0, 0}, {1, 0, 0}, {0.5, 0, 1}));
  s.objects.push_back(triangle_object("vertex", {0, 1, 0}, {-1, 2, 1}, {1, 2, -1}));
  s.objects.push_back(triangle_object("through", {0.5, -1, -1}, {0.5, 2, -1}, {0.5, 0.5, 2}));
  // The plane x = 0 holds the base's edge from (0,0,0) to (0,1,0); this one also holds its vertex
  // (0,1,0) on its own edge.
  s.objects.push_back(triangle_object("edge-on", {0, -2, -1}, {0, 2, -1}, {0, 0, 1}));
  // x + y = 1 holds the base's hypotenuse.
  s.objects.push_back(triangle_object("hypotenuse", {1, 0, -1}, {0, 1, -1}, {0.5, 0.5, 1}));
  return s;
}

// Random triangles with corners on a 5 x 5 x 5 lattice of dyadic points: many planes hold vertices of
// other triangles exactly, many triangles are coplanar or touch along edges.
Scene lattice(int n) {
  Scene s;
  Random rng(0x1a77);
  while (int(s.objects.size()) < n) {
    glm::dvec3 p[3];
    for (auto& q : p)
      q = glm::dvec3(double(rng.next() % 5), double(rng.next() % 5), double(rng.next() % 5)) * 0.25;
    if (is_degenerate_triangle(p[0], p[1], p[2])) continue;
    s.objects.push_back(triangle_object("l" + std::to_string(s.objects.size()), p[0], p[1], p[2]));
  }
  return s;
}

// `n` triangles sharing the apex (0, 0, 0), tilted alternately so that they cross each other: every
// plane goes through a vertex of every other triangle.
Scene apex_fan(int n) {
  Scene s;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / n, b = a + 2.0 * 3.141592653589793 * 1.5 / n;
    const double h = (i % 2 ? 0.4 : -0.4);
    s.objects.push_back(triangle_object("f" + std::to_string(i), {0, 0, 0}, {std::cos(a), std::sin(a), h},
                                        {std::cos(b), std::sin(b), -h}));
  }
  return s;
}

// A real mesh with degenerate input mixed in: some vertices repeated (a copy at the same position, used
// by some triangles instead of the original), some triangles repeated, and zero-area triangles (a
// corner repeated, or three exactly collinear points on an edge of the mesh).
Scene degenerate_mix(Scene s) {
  Random rng(0xde9e);
  for (Object& o : s.objects) {
    Mesh& m = o.mesh;
    const std::size_t n = m.triangles.size();
    auto copy_vertex = [&](uint32_t v) {
      m.positions.push_back(m.positions[v]);
      if (m.normals.size() > v) m.normals.push_back(m.normals[v]);
      if (m.colors.size() > v) m.colors.push_back(m.colors[v]);
      if (m.uvs.size() > v) m.uvs.push_back(m.uvs[v]);
      return uint32_t(m.positions.size() - 1);
    };
    for (std::size_t i = 0; i < n; i += 7)
      m.triangles[i][0] = copy_vertex(m.triangles[i][0]);                           // repeated vertex
    for (std::size_t i = 3; i < n; i += 11) m.triangles.push_back(m.triangles[i]);  // repeated triangle
    for (std::size_t i = 5; i < n; i += 13) {
      const auto t = m.triangles[i];
      m.triangles.push_back({t[0], t[1], t[0]});  // a corner repeated
      const glm::dvec3 a = m.positions[t[1]], b = m.positions[t[2]];
      const glm::dvec3 mid = a + 0.5 * (b - a);
      if (is_degenerate_triangle(a, mid, b)) {  // exactly collinear (it is unless rounding moved mid)
        const uint32_t v = copy_vertex(t[1]);
        m.positions[v] = mid;
        m.triangles.push_back({t[1], v, t[2]});
      }
    }
    if (!m.triangle_group.empty()) m.triangle_group.resize(m.triangles.size(), 0);
  }
  return s;
}

Scene mesh(const std::string& path) {
  return load_scene(path);
}

Scene validated(Scene s) {
  validate_scene(s);
  return s;
}

std::string scale_label(double scale) {
  if (scale == 1.0) return "1";
  const int e = int(std::lround(std::log10(scale)));
  return "1e" + std::to_string(e);
}

}  // namespace

std::vector<Case> all_cases(const std::string& mesh_dir) {
  std::vector<Case> cases;
  auto add = [&](const std::string& family, const std::string& variant, const std::string& description,
                 bool quick, std::function<Scene()> make, uint32_t views = kAllViews,
                 const std::string& file = "") {
    const std::string name = family + "/" + variant;
    cases.push_back({name, family, description, quick, views, 0, file,
                     [name, make] { return with_source(make(), name); }});
  };
  // Meshes of thousands of triangles: fewer views and none of the far eyes (from 1e6 diagonals a
  // fragment spans 1e-8 rad, and the exact checker's predicates then mostly need exact arithmetic:
  // seconds per view); eyes-far/bones takes a real mesh that far.
  auto large = [&](std::size_t views) {
    cases.back().views &= ~uint32_t(kFar);
    cases.back().view_count = views;
  };
  const std::string elephant = mesh_dir + "/elephant.off";
  const std::string bones = mesh_dir + "/bones.off";

  // Scale: the same scenes at 1e-6 .. 1e6, and 1e7 from the origin. An absolute epsilon is too coarse
  // for the small ones and finer than rounding for the big and far ones.
  struct Scaled {
    std::string label;
    double scale;
    glm::dvec3 offset;
  };
  std::vector<Scaled> scalings;
  for (double s : {1e-6, 1e-3, 1.0, 1e3, 1e6})
    scalings.push_back({"scale-" + scale_label(s), s, glm::dvec3(0.0)});
  scalings.push_back({"offset-1e7", 1.0, glm::dvec3(1e7, -1e7, 1e7)});
  for (const Scaled& sc : scalings) {
    const std::string how =
        sc.label.rfind("offset", 0) == 0 ? "moved to (1e7, -1e7, 1e7)" : "scaled by " + scale_label(sc.scale);
    const double scale = sc.scale;
    const glm::dvec3 offset = sc.offset;
    add(sc.label, "pinwheel", "pinwheel (cyclic overlap, 6 triangles) " + how, true,
        [=] { return scaled_and_moved(generated("pinwheel", "{}"), scale, offset); });
    add(sc.label, "crossing", "two crossing quads " + how, true,
        [=] { return scaled_and_moved(generated("crossing", "{}"), scale, offset); });
    add(sc.label, "shells", "two nested closed spheres (240 triangles) " + how, true, [=] {
      return scaled_and_moved(generated("nested-shells", R"({"shells": 2, "segments": 12})"), scale, offset);
    });
    add(
        sc.label, "elephant", "elephant.off (closed, 5,558 triangles) " + how, false,
        [=] { return scaled_and_moved(mesh(elephant), scale, offset); }, kAllViews, elephant);
    large(6);
  }

  for (double angle : {1e-3, 1e-6, 1e-9, 1e-12}) {
    const std::string a = scale_label(angle);
    add("near-coplanar", "pair-" + a, "two triangles crossing at a dihedral angle of " + a + " rad", true,
        [=] { return near_coplanar_pair(angle); });
  }
  add("near-coplanar", "fan-1e-6", "8 large triangles within 1e-6 rad of one plane, crossing pairwise", true,
      [] { return near_coplanar_fan(8, 1e-6); });
  add("near-coplanar", "fan-1e-12", "8 large triangles within 1e-12 rad of one plane, crossing pairwise",
      true, [] { return near_coplanar_fan(8, 1e-12); });
  add("near-coplanar", "fan-16-1e-9", "16 large triangles within 1e-9 rad of one plane, crossing pairwise",
      false, [] { return near_coplanar_fan(16, 1e-9); });

  add("coplanar", "stack-12", "12 overlapping triangles on one plane and 3 crossing it", true,
      [] { return coplanar_overlap(12); });
  add("coplanar", "random-100", "100 random overlapping triangles on one plane and 3 crossing it", true,
      [] { return coplanar_overlap(100); });

  for (double aspect : {1e6, 1e9, 1e12}) {
    const std::string a = scale_label(aspect);
    add("sliver", "aspect-" + a, "8 crossing slivers of aspect ratio " + a + " and a wall through them", true,
        [=] { return slivers(aspect); });
  }

  add("touching", "vertex-edge",
      "triangles sharing an edge and a vertex, planes along edges and through vertices", true,
      [] { return touching(); });
  add("through-vertices", "lattice-24",
      "24 triangles with corners on a 5^3 lattice: planes through other vertices", true,
      [] { return lattice(24); });
  add("through-vertices", "lattice-60",
      "60 triangles with corners on a 5^3 lattice: planes through other vertices", false,
      [] { return lattice(60); });
  add("through-vertices", "apex-fan-12", "12 crossing triangles sharing one apex", true,
      [] { return apex_fan(12); });

  // As loading gives them (validate_scene drops the zero-area triangles), and straight to build_bsp.
  const std::string pig = mesh_dir + "/pig.off";
  const std::string mix = " with repeated vertices, repeated triangles and zero-area triangles";
  add(
      "degenerate", "pig", "pig.off" + mix + ", validated as load_scene does", true,
      [=] { return validated(degenerate_mix(mesh(pig))); }, kAllViews, pig);
  add(
      "degenerate", "pig-unvalidated", "pig.off" + mix + ", given to build_bsp without validate_scene", true,
      [=] { return degenerate_mix(mesh(pig)); }, kAllViews, pig);
  add(
      "degenerate", "elephant", "elephant.off" + mix + ", validated as load_scene does", false,
      [=] { return validated(degenerate_mix(mesh(elephant))); }, kAllViews, elephant);
  large(6);
  add(
      "degenerate", "elephant-unvalidated",
      "elephant.off" + mix + ", given to build_bsp without validate_scene", false,
      [=] { return degenerate_mix(mesh(elephant)); }, kAllViews, elephant);
  large(6);

  // Eyes: one kind of view per case.
  struct EyeKind {
    std::string label, description;
    uint32_t kind;
  };
  const std::vector<EyeKind> eye_kinds = {
      {"eyes-on-plane", "eyes exactly on splitting planes (input corners)", kOnPlane},
      {"eyes-off-plane", "eyes 1e-12 diagonals off splitting planes", kOffPlane},
      {"eyes-far", "eyes 1e6 diagonals away", kFar},
      {"eyes-ortho", "orthographic views", kOrtho},
  };
  for (const EyeKind& e : eye_kinds) {
    add(
        e.label, "crossing", "crossing: " + e.description, true, [] { return generated("crossing", "{}"); },
        e.kind);
    add(
        e.label, "lattice-24", "lattice-24: " + e.description, true, [] { return lattice(24); }, e.kind);
    add(
        e.label, "bones", "bones.off: " + e.description, false, [=] { return mesh(bones); }, e.kind, bones);
    cases.back().view_count = e.kind == kFar ? 2 : 4;
  }

  // Real meshes at scale 1 (the scale cases above take elephant through the scales), and bones far out.
  struct MeshFile {
    std::string file;
    bool quick, large;
  };
  for (const MeshFile& m : std::vector<MeshFile>{{"tetra_intersected_by_triangle.off", true, false},
                                                 {"pig.off", true, false},
                                                 {"teapot_npm.off", false, false},
                                                 {"mask_cone.off", false, true},
                                                 {"bones.off", false, true},
                                                 {"elephant.off", false, true},
                                                 {"spot.obj", false, true}}) {
    const std::string path = mesh_dir + "/" + m.file;
    add(
        "mesh", m.file.substr(0, m.file.rfind('.')), m.file, m.quick, [=] { return mesh(path); }, kAllViews,
        path);
    if (m.large) large(6);
  }
  const std::string pig_file = mesh_dir + "/pig.off";
  add(
      "mesh", "pig-scale-1e-6", "pig.off scaled by 1e-6", true,
      [=] { return scaled_and_moved(mesh(pig_file), 1e-6, glm::dvec3(0.0)); }, kAllViews, pig_file);
  add(
      "mesh", "pig-offset-1e7", "pig.off moved to (1e7, -1e7, 1e7)", false,
      [=] { return scaled_and_moved(mesh(pig_file), 1.0, glm::dvec3(1e7, -1e7, 1e7)); }, kAllViews, pig_file);
  add(
      "mesh", "bones-offset-1e7", "bones.off moved to (1e7, -1e7, 1e7)", false,
      [=] { return scaled_and_moved(mesh(bones), 1.0, glm::dvec3(1e7, -1e7, 1e7)); }, kAllViews, bones);
  large(6);
  add(
      "mesh", "bones-scale-1e-6", "bones.off scaled by 1e-6", false,
      [=] { return scaled_and_moved(mesh(bones), 1e-6, glm::dvec3(0.0)); }, kAllViews, bones);
  large(6);
  return cases;
}

// ---- views --------------------------------------------------------------------------------------

std::vector<View> case_views(const Scene& scene, uint32_t kinds, std::size_t count) {
  const Bounds b = scene.bounds();
  const glm::dvec3 lo = b.min, hi = b.max, c = b.center();
  const double diag = std::max(b.diagonal(), 1e-300);
  std::vector<std::array<glm::dvec3, 3>> input;  // the translucent input triangles
  for (const Object& o : scene.objects)
    if (o.translucent)
      for (const auto& t : o.mesh.triangles)
        input.push_back({o.mesh.positions[t[0]], o.mesh.positions[t[1]], o.mesh.positions[t[2]]});

  std::vector<uint32_t> named;
  for (uint32_t k = 1; k < kAllViews; k <<= 1)
    if (kinds & k) named.push_back(k);
  std::vector<View> views;
  if (named.empty()) return views;
  Random rng(0xe7e5);
  auto eye = [](const glm::dvec3& p) {
    View v;
    for (int k = 0; k < 3; ++k) v.eye[k] = p[k];
    return v;
  };
  // Input triangles picked along a low-discrepancy sequence, so a few picks spread over the input.
  auto pick = [&](std::size_t r) -> const std::array<glm::dvec3, 3>& {
    const double golden = 0.6180339887498949;
    return input[std::size_t(std::fmod(0.5 + golden * double(r), 1.0) * double(input.size())) % input.size()];
  };
  for (std::size_t r = 0; views.size() < count; ++r) {
    for (uint32_t kind : named) {
      if (views.size() >= count && r > 0) break;
      switch (kind) {
        case kInside:
          views.push_back(
              eye(r == 0 ? c : lo + glm::dvec3(rng.uniform(), rng.uniform(), rng.uniform()) * (hi - lo)));
          break;
        case kAround:
          views.push_back(eye(c + rng.direction() * diag * (0.6 + rng.uniform())));
          break;
        case kOnPlane:
          if (!input.empty()) views.push_back(eye(pick(2 * r)[r % 3]));
          break;
        case kOffPlane:
          if (!input.empty()) {
            const auto& t = pick(2 * r + 1);
            const glm::dvec3 n = glm::normalize(glm::cross(t[1] - t[0], t[2] - t[0]));
            views.push_back(eye(t[r % 3] + 1e-12 * diag * n));
            views.push_back(eye(t[r % 3] - 1e-12 * diag * n));
          }
          break;
        case kFar:
          views.push_back(eye(c + rng.direction() * diag * 1e6));
          break;
        case kOrtho: {
          View v = eye(c);
          const glm::dvec3 d = rng.direction();
          for (int k = 0; k < 3; ++k) v.direction[k] = d[k];
          v.orthographic = true;
          views.push_back(v);
          break;
        }
        default:
          break;
      }
    }
    if (input.empty() && (kinds & ~(kOnPlane | kOffPlane)) == 0) break;
  }
  return views;
}

std::vector<Camera> coverage_cameras(const Scene& scene) {
  const Bounds b = scene.bounds();
  std::vector<Camera> cameras = default_cameras(b);
  Camera ortho = cameras.front();
  ortho.name = "ortho";
  const double radius = std::max(0.5 * b.diagonal(), 1e-300);
  ortho.eye = b.center() + 2.5 * radius * glm::normalize(glm::dvec3(-0.35, -0.6, 0.72));
  ortho.orthographic = true;
  cameras.push_back(ortho);
  return cameras;
}

namespace {

// From far away, count_order_violations() on the whole list degrades to testing every pair (its broad
// phase compares cone axes to about 1e-7 rad, and 1e6 diagonals away the whole scene lies within 1e-6
// rad), so far eyes are checked tile by tile: the fragments are projected from the eye (in double, onto
// the plane facing the scene's centre), binned by their bounding boxes, grown by a margin far above the
// rounding, into a grid, and each pair whose boxes overlap goes to the exact checker alone. Two
// fragments can occlude each other only if their projections overlap.
std::size_t violations_by_tiles(const ExactPoints& points, const std::vector<Triangle>& tris,
                                const glm::dvec3& eye, const glm::dvec3& centre) {
  const glm::dvec3 w = glm::normalize(centre - eye);
  const glm::dvec3 u =
      glm::normalize(glm::cross(w, std::fabs(w.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0)));
  const glm::dvec3 v = glm::cross(w, u);
  struct Box {
    double x0, y0, x1, y1;
  };
  std::vector<Box> boxes(tris.size());
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    Box b{1e300, 1e300, -1e300, -1e300};
    for (uint32_t i : tris[t]) {
      const glm::dvec3 q = points.approx(i) - eye;
      const double z = glm::dot(q, w);
      if (!(z > 0.0)) return count_order_violations(points, tris, eye).violations;  // not all in front
      const double x = glm::dot(q, u) / z, y = glm::dot(q, v) / z;
      b = {std::min(b.x0, x), std::min(b.y0, y), std::max(b.x1, x), std::max(b.y1, y)};
    }
    boxes[t] = b;
    x0 = std::min(x0, b.x0), y0 = std::min(y0, b.y0), x1 = std::max(x1, b.x1), y1 = std::max(y1, b.y1);
  }
  const double extent = std::max({x1 - x0, y1 - y0, 1e-300});
  const double margin =
      1e-6 * extent;  // the rounding of the projection is below 1e-6 of it up to 1e9 diagonals
  const int grid = std::clamp(int(std::sqrt(double(tris.size()))), 1, 512);
  const double cell = extent * (1.0 + 1e-9) / grid;
  auto index = [&](double c, double lo) { return std::clamp(int(std::floor((c - lo) / cell)), 0, grid - 1); };
  for (Box& b : boxes) b = {b.x0 - margin, b.y0 - margin, b.x1 + margin, b.y1 + margin};
  std::vector<std::vector<uint32_t>> tiles(std::size_t(grid) * std::size_t(grid));
  for (uint32_t t = 0; t < tris.size(); ++t) {
    const Box& b = boxes[t];
    for (int j = index(b.y0, y0); j <= index(b.y1, y0); ++j)
      for (int i = index(b.x0, x0); i <= index(b.x1, x0); ++i)
        tiles[std::size_t(j) * std::size_t(grid) + std::size_t(i)].push_back(t);
  }
  // Each pair whose boxes overlap is checked once: in the tile holding the low corner of the overlap.
  std::size_t violations = 0;
  std::vector<Triangle> pair(2);
  for (int j = 0; j < grid; ++j) {
    for (int i = 0; i < grid; ++i) {
      const std::vector<uint32_t>& tile = tiles[std::size_t(j) * std::size_t(grid) + std::size_t(i)];
      for (std::size_t p = 0; p < tile.size(); ++p) {
        for (std::size_t q = p + 1; q < tile.size(); ++q) {
          const Box &a = boxes[tile[p]], &b = boxes[tile[q]];
          if (a.x1 < b.x0 || b.x1 < a.x0 || a.y1 < b.y0 || b.y1 < a.y0) continue;
          if (index(std::max(a.x0, b.x0), x0) != i || index(std::max(a.y0, b.y0), y0) != j) continue;
          pair[0] = tris[tile[p]];  // tile lists are in draw order
          pair[1] = tris[tile[q]];
          violations += count_order_violations(points, pair, eye).violations;
        }
      }
    }
  }
  return violations;
}

}  // namespace

std::size_t order_violations(const BspModel& model, const ExactPoints& points, const View& view) {
  std::vector<uint32_t> order;
  back_to_front_triangles(model, view, OrderMethod::Bsp, order);
  const glm::dvec3 lo(model.bounds_min[0], model.bounds_min[1], model.bounds_min[2]);
  const glm::dvec3 hi(model.bounds_max[0], model.bounds_max[1], model.bounds_max[2]);
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double diag = std::max(glm::length(hi - lo), 1e-300);
  glm::dvec3 eye(view.eye[0], view.eye[1], view.eye[2]);
  if (view.orthographic) {
    // The nearest eye back along the direction from which the tree gives the same order: the check is
    // then of this very order (and cheaper than from farther away).
    const glm::dvec3 d = glm::normalize(glm::dvec3(view.direction[0], view.direction[1], view.direction[2]));
    std::vector<uint32_t> perspective;
    for (double distance : {1e3, 1e4, 1e5, 1e6, 1e9}) {
      eye = centre - d * (distance * diag);
      View v;
      for (int k = 0; k < 3; ++k) v.eye[k] = eye[k];
      back_to_front_triangles(model, v, OrderMethod::Bsp, perspective);
      if (perspective == order) break;
    }
  }
  const std::vector<Triangle> tris = test::triangles_in_order(model, order);
  if (glm::length(eye - centre) > 4.0 * diag && tris.size() > 16)
    return violations_by_tiles(points, tris, eye, centre);
  return count_order_violations(points, tris, eye).violations;
}

// ---- kernels ------------------------------------------------------------------------------------

BuildOptions KernelVariant::apply(BuildOptions options) const {
  options.kernel = kernel;
  options.epsilon = epsilon;
  options.epsilon_absolute = epsilon_absolute;
  return options;
}

std::vector<KernelVariant> kernel_variants() {
  return {{"exact", ArithmeticKernel::Exact, 1e-5, false},
          {"filtered", ArithmeticKernel::Filtered, 1e-5, false},
          {"double", ArithmeticKernel::Double, 1e-5, false},
          {"double-abs", ArithmeticKernel::Double, 1e-5, true}};
}

KernelVariant find_kernel_variant(const std::string& name) {
  for (const KernelVariant& k : kernel_variants())
    if (k.name == name) return k;
  throw std::invalid_argument("unknown kernel '" + name + "' (exact, filtered, double or double-abs)");
}

// ---- measuring ----------------------------------------------------------------------------------

const char* status_name(Status status) {
  switch (status) {
    case Status::Ok:
      return "ok";
    case Status::Error:
      return "error";
    case Status::Crash:
      return "crash";
    case Status::Timeout:
      return "timeout";
  }
  return "?";
}

std::string error_kind(const std::string& message, bool build_error) {
  auto has = [&](const char* s) { return message.find(s) != std::string::npos; };
  if (!build_error) return has("out of memory") ? "out of memory" : "other";
  if (has("--max-fragments")) return "fragment limit";
  if (has("--max-memory-mb")) return "memory limit";
  if (has("outside the supported range")) return "coordinate range";
  if (has("2^-300")) return "plane range";
  if (has("not implemented")) return "not implemented";
  return "other";
}

namespace {

static_assert(std::is_trivially_copyable<Measurement>::value, "Measurement crosses a pipe as bytes");

Measurement failed(Status status, const std::string& kind, const std::string& message) {
  Measurement m;
  m.status = status;
  copy_text(m.error_kind, sizeof m.error_kind, kind);
  copy_text(m.message, sizeof m.message, message);
  return m;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// measure(), calling `progress` once the build is done and after each view and camera checked, so
// that a parent process has the latest counts if the child is stopped.
Measurement measure_reporting(const Case& c, const MeasureOptions& options,
                              const std::function<void(const Measurement&)>& progress) {
  Scene scene;
  try {
    scene = c.make();
  } catch (const InputError& e) {
    return failed(Status::Error, "input", e.what());
  }
  BuildOptions build = options.build;
  build.exact_vertices = true;
  build.progress = nullptr;
  BuildResult r;
  Measurement m;
  try {
    const auto t0 = std::chrono::steady_clock::now();
    r = build_bsp(scene, build);
    m.build_seconds = seconds_since(t0);
  } catch (const BuildError& e) {
    Measurement refused = failed(Status::Error, error_kind(e.what(), true), e.what());
    refused.build_error = 1;
    return refused;
  } catch (const std::bad_alloc&) {
    return failed(Status::Error, "out of memory", "out of memory (address-space limit)");
  } catch (const std::exception& e) {
    return failed(Status::Error, "other", e.what());
  }
  m.status = Status::Ok;
  m.input_triangles = r.stats.input_triangles;
  m.fragments = r.model.translucent_triangles;
  m.depth = r.stats.depth;
  if (progress) progress(m);

  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<View> views =
      case_views(scene, c.views, c.view_count ? c.view_count : options.view_count);
  m.views_planned = views.size();
  try {
    for (const View& view : views) {
      const std::size_t v = order_violations(r.model, r.exact_vertices, view);
      ++m.views;
      m.violations += v;
      m.violating_views += v > 0;
      m.check_seconds = seconds_since(t0);
      if (progress) progress(m);
    }
  } catch (const std::exception& e) {  // a model the checker rejects (an index out of range, ...)
    m.status = Status::Error;
    copy_text(m.error_kind, sizeof m.error_kind, "invalid model");
    copy_text(m.message, sizeof m.message, std::string("order check: ") + e.what());
    m.check_seconds = seconds_since(t0);
    return m;
  }
  if (options.coverage) {
    try {
      Renderer renderer;
      const BspModel flat = flat_model(scene);
      RenderSettings settings;
      settings.width = settings.height = options.coverage_size;
      for (const Camera& camera : coverage_cameras(scene)) {
        const CoverageDefects d = coverage_defects(renderer, flat, r.model, camera, settings);
        ++m.coverage_cameras;
        m.coverage_differing += d.pixels_differing;
        m.coverage_fewer += d.pixels_fewer;
        m.coverage_more += d.pixels_more;
        m.coverage_covered += d.pixels_covered;
        m.coverage_gpu_differing += d.gpu_pixels_differing;
        m.coverage_gpu_noise += d.gpu_reference_noise;
        m.coverage_saturated += d.pixels_saturated;
        m.check_seconds = seconds_since(t0);
        if (progress) progress(m);
      }
    } catch (const std::exception& e) {  // no GL context: the case still has its order result
      m.coverage_cameras = 0;
      copy_text(m.message, sizeof m.message, std::string("coverage not measured: ") + e.what());
    }
  }
  m.check_seconds = seconds_since(t0);
  m.checks_complete = 1;
  return m;
}

}  // namespace

Measurement measure(const Case& c, const MeasureOptions& options) {
  return measure_reporting(c, options, nullptr);
}

Measurement measure_in_child(const Case& c, const MeasureOptions& options, const bench::ChildLimits& limits) {
  auto bytes = [](const Measurement& m) { return std::string(reinterpret_cast<const char*>(&m), sizeof m); };
  const bench::ChildRun run = bench::run_in_child(
      [&](const bench::SendToParent& send) {
        return bytes(measure_reporting(c, options, [&](const Measurement& m) { send(bytes(m)); }));
      },
      limits);
  Measurement m;
  // How far the child got, if it did not finish.
  if (!run.sent.empty() && run.sent.back().size() == sizeof m)
    std::memcpy(&m, run.sent.back().data(), sizeof m);
  const bool built = m.status == Status::Ok;
  switch (run.outcome) {
    case bench::ChildRun::Outcome::Returned:
      if (run.bytes.size() == sizeof m) {
        std::memcpy(&m, run.bytes.data(), sizeof m);
        break;
      }
      m = failed(Status::Crash, "", "child sent a malformed result");
      break;
    case bench::ChildRun::Outcome::TimedOut:
      if (built) {  // the build finished in time: the kernel's result stands, the checks are partial
        copy_text(m.message, sizeof m.message,
                  "checks stopped at the time limit after " + std::to_string(m.views) + " of " +
                      std::to_string(m.views_planned) + " views, " + std::to_string(m.coverage_cameras) +
                      " coverage cameras");
        break;
      }
      m.status = Status::Timeout;
      copy_text(m.message, sizeof m.message, run.error + " (in the build)");
      break;
    case bench::ChildRun::Outcome::Signaled:
    case bench::ChildRun::Outcome::Exited:
    case bench::ChildRun::Outcome::NotStarted:
      m.status = Status::Crash;
      m.signal = run.signal;
      copy_text(m.message, sizeof m.message,
                run.error + (built ? " (in the checks; the build had finished)" : ""));
      break;
  }
  m.peak_rss_bytes = run.peak_rss_bytes;
  return m;
}

}  // namespace lucent::robustness
