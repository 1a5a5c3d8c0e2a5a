// validate_scene and the Scene queries: the one place that decides what a well-formed scene is.
//
// Checks every value the later stages rely on (finite numbers, indices in range, attribute arrays of
// the right size, usable cameras) and removes zero-area triangles with the exact collinearity test, so
// that the BSP builder never sees a triangle without a plane. It records each mesh's topology
// (mesh_topology: closed or open, boundary and non-manifold edges) in the scene's LoadStats; an open or
// non-manifold mesh is valid input, so it is reported, not refused.
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "lucent/geometry.hpp"

namespace lucent {
namespace {

// Beyond this a scene is a corrupt count rather than geometry this toolkit can build a BSP for.
constexpr std::size_t kMaxTriangles = std::size_t(1) << 30;

constexpr double kMaxCoordinate = 1e30;
const double kMinCoordinate = std::ldexp(1.0, -300);

bool finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
template <int N>
bool finite(const glm::vec<N, float>& v) {
  for (int i = 0; i < N; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

class SceneValidator {
 public:
  explicit SceneValidator(Scene& scene) : scene_(scene) {}

  void run() {
    std::size_t dropped = 0, total = 0;
    std::vector<MeshTopology> topology;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      Object& o = scene_.objects[i];
      element_ = "objects[" + std::to_string(i) + "] (" + o.name + ")";
      check_mesh(o.mesh);
      check_material(o.material);
      dropped += drop_degenerate(o.mesh);
      total += o.mesh.triangles.size();
      topology.push_back(mesh_topology(o.mesh));
      if (total > kMaxTriangles)
        fail("more than " + std::to_string(kMaxTriangles) + " triangles in the scene");
    }
    for (std::size_t i = 0; i < scene_.cameras.size(); ++i) check_camera(scene_.cameras[i], i);
    // Repeated validation (a generated scene placed in a scene file) must not count twice.
    scene_.stats.dropped_degenerate += dropped;
    scene_.stats.input_triangles = total + scene_.stats.dropped_degenerate;
    scene_.stats.topology = std::move(topology);  // recomputed on every validation: assigned, not added
    if (total == 0) {
      element_.clear();
      fail(scene_.stats.dropped_degenerate > 0
               ? "no triangles (all " + std::to_string(scene_.stats.dropped_degenerate) + " have zero area)"
               : "no triangles");
    }
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(scene_.source + ": " + (element_.empty() ? "" : element_ + ": ") + problem);
  }

  void check_size(std::size_t size, std::size_t expected, const char* what, const char* per) const {
    if (size != 0 && size != expected)
      fail(std::string(what) + " array has " + std::to_string(size) + " entries for " +
           std::to_string(expected) + " " + per);
  }

  void check_mesh(const Mesh& m) const {
    const std::size_t nv = m.positions.size();
    if (nv > std::numeric_limits<uint32_t>::max()) fail("more vertices than 32-bit indices can address");
    check_size(m.normals.size(), nv, "normal", "vertices");
    check_size(m.colors.size(), nv, "colour", "vertices");
    check_size(m.uvs.size(), nv, "texture coordinate", "vertices");
    check_size(m.triangle_group.size(), m.triangles.size(), "triangle group", "triangles");
    for (std::size_t v = 0; v < nv; ++v) {
      if (!finite(m.positions[v])) fail("vertex " + std::to_string(v) + " has a non-finite coordinate");
      // The .lbsp keeps positions as float offsets from an origin inside the bounds: offsets past the
      // float range would become infinite after the whole build. 1e30 leaves room for any extent.
      if (glm::any(glm::greaterThan(glm::abs(m.positions[v]), glm::dvec3(kMaxCoordinate))))
        fail("vertex " + std::to_string(v) + " has a coordinate beyond +-1e30 (.lbsp stores float offsets)");
      // The runtime's exact side test works on coordinates 0 or of magnitude in [2^-300, 2^300]; below
      // that it can pick the wrong side (found by fuzz_build). No float-derived value is that small.
      for (int k = 0; k < 3; ++k)
        if (m.positions[v][k] != 0.0 && std::fabs(m.positions[v][k]) < kMinCoordinate)
          fail("vertex " + std::to_string(v) + " has a non-zero coordinate below 2^-300 in magnitude");
    }
    for (std::size_t v = 0; v < m.normals.size(); ++v)
      if (!finite(m.normals[v])) fail("vertex " + std::to_string(v) + " has a non-finite normal");
    for (std::size_t v = 0; v < m.uvs.size(); ++v)
      if (!finite(m.uvs[v])) fail("vertex " + std::to_string(v) + " has a non-finite texture coordinate");
    for (std::size_t v = 0; v < m.colors.size(); ++v) {
      const glm::vec4& c = m.colors[v];
      if (!finite(c) || glm::any(glm::lessThan(c, glm::vec4(0.0f))) ||
          glm::any(glm::greaterThan(c, glm::vec4(1.0f))))
        fail("vertex " + std::to_string(v) + " has a colour outside [0, 1]");
    }
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (uint32_t index : m.triangles[t])
        if (index >= nv)
          fail("face " + std::to_string(t) + ": vertex index " + std::to_string(index) +
               " is out of range (" + std::to_string(nv) + " vertices)");
    for (std::size_t t = 0; t < m.triangle_group.size(); ++t)
      if (m.triangle_group[t] >= m.group_names.size())
        fail("face " + std::to_string(t) + ": group " + std::to_string(m.triangle_group[t]) +
             " does not exist");
  }

  void check_material(const Material& material) const {
    const glm::vec4& c = material.base_rgba;
    if (!finite(c) || glm::any(glm::lessThan(c, glm::vec4(0.0f))) ||
        glm::any(glm::greaterThan(c, glm::vec4(1.0f))))
      fail("material colour is outside [0, 1]");
  }

  void check_camera(const Camera& c, std::size_t i) {
    element_ = "cameras[" + std::to_string(i) + "] (" + c.name + ")";
    if (!finite(c.eye) || !finite(c.target) || !finite(c.up) || !std::isfinite(c.fov_deg))
      fail("non-finite value");
    const glm::dvec3 view = c.target - c.eye;
    if (view == glm::dvec3(0.0)) fail("eye and target are the same point");
    if (glm::length(glm::cross(view, c.up)) <= 1e-12 * glm::length(view) * glm::length(c.up))
      fail("up is zero or parallel to the view direction");
    if (!c.orthographic && !(c.fov_deg > 0.0 && c.fov_deg < 180.0)) fail("fov must be in (0, 180) degrees");
  }

  // Keeps vertex arrays as they are (unused vertices are harmless); only triangles are removed.
  std::size_t drop_degenerate(Mesh& m) const {
    std::size_t kept = 0;
    const bool grouped = !m.triangle_group.empty();
    for (std::size_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      const bool degenerate =
          tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
          is_degenerate_triangle(m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]]);
      if (degenerate) continue;
      m.triangles[kept] = tri;
      if (grouped) m.triangle_group[kept] = m.triangle_group[t];
      ++kept;
    }
    const std::size_t dropped = m.triangles.size() - kept;
    m.triangles.resize(kept);
    if (grouped) m.triangle_group.resize(kept);
    return dropped;
  }

  Scene& scene_;
  std::string element_;
};

}  // namespace

void validate_scene(Scene& scene) {
  SceneValidator(scene).run();
}

std::size_t LoadStats::closed_objects() const {
  std::size_t n = 0;
  for (const MeshTopology& t : topology) n += t.closed;
  return n;
}

std::size_t Scene::triangle_count() const {
  std::size_t n = 0;
  for (const Object& o : objects) n += o.mesh.triangles.size();
  return n;
}

std::size_t Scene::translucent_triangle_count() const {
  std::size_t n = 0;
  for (const Object& o : objects)
    if (o.translucent) n += o.mesh.triangles.size();
  return n;
}

Bounds Scene::bounds() const {
  Bounds b{glm::dvec3(std::numeric_limits<double>::infinity()),
           glm::dvec3(-std::numeric_limits<double>::infinity())};
  for (const Object& o : objects)
    for (const glm::dvec3& p : o.mesh.positions) {
      b.min = glm::min(b.min, p);
      b.max = glm::max(b.max, p);
    }
  return b;
}

// Directions chosen off every axis and coordinate plane (and not symmetric to each other), so that no
// default eye lies exactly in the plane of an axis-aligned triangle, where its order would be ambiguous.
Scene scaled_and_moved(Scene scene, double scale, const glm::dvec3& offset) {
  for (Object& o : scene.objects)
    for (glm::dvec3& p : o.mesh.positions) p = p * scale + offset;
  for (Camera& c : scene.cameras) {
    c.eye = c.eye * scale + offset;
    c.target = c.target * scale + offset;
  }
  return scene;
}

std::vector<Camera> default_cameras(const Bounds& bounds) {
  const glm::dvec3 center = bounds.empty() ? glm::dvec3(0.0) : bounds.center();
  double radius = bounds.empty() ? 1.0 : 0.5 * bounds.diagonal();
  if (!(radius > 0.0)) radius = 1.0;
  static const glm::dvec3 kDirections[3] = {
      {0.412, 0.317, 0.854}, {-0.731, 0.443, 0.519}, {0.286, -0.574, -0.767}};
  std::vector<Camera> cameras;
  for (int i = 0; i < 3; ++i) {
    Camera c;
    c.name = "default" + std::to_string(i);
    c.eye = center + 2.5 * radius * glm::normalize(kDirections[i]);
    c.target = center;
    c.up = glm::dvec3(0.0, 1.0, 0.0);
    c.fov_deg = 50.0;  // the bounding sphere at 2.5 radii spans 47 degrees
    cameras.push_back(c);
  }
  return cameras;
}

}  // namespace lucent
