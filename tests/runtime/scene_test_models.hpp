// Built models for the scene-order and order-update tests (built once per test binary), and the
// combined draw of several moving models for the exact order checker. The checker gets each model's
// exact vertices (the builder's, not the file's float positions: those are rounded, and split
// fragments off their planes by a rounding make violations of their own) moved by the transform in
// exact arithmetic, so transforms whose rotation has integer entries (quarter turns) give the exact
// moved models.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "exact_points_impl.hpp"  // builder/src: the exact points, to move them exactly
#include "lucent/build.hpp"
#include "lucent/geometry.hpp"
#include "lucent/runtime.hpp"
#include "support/data.hpp"

namespace lucent::test {

/// The BSP of a mesh of data/meshes, built once.
inline const BuildResult& built_result(const std::string& name) {
  static std::map<std::string, std::unique_ptr<BuildResult>> cache;
  auto& slot = cache[name];
  if (!slot) slot = std::make_unique<BuildResult>(build_bsp(load_scene(mesh_path(name))));
  return *slot;
}
inline const BspModel& built_mesh(const std::string& name) {
  return built_result(name).model;
}

/// A mesh of data/meshes built with the split budget (`lucent build --max-growth G`), once.
inline const BspModel& budgeted_mesh(const std::string& name, double max_growth) {
  static std::map<std::string, std::unique_ptr<BspModel>> cache;
  auto& slot = cache[name + " " + std::to_string(max_growth)];
  if (!slot) {
    BuildOptions options;
    options.max_growth = max_growth;
    options.exact_vertices = false;
    slot = std::make_unique<BspModel>(build_bsp(load_scene(mesh_path(name)), options).model);
  }
  return *slot;
}

inline std::size_t unresolved_nodes(const BspModel& m) {
  std::size_t count = 0;
  for (const BspNode& n : m.nodes) count += n.unresolved ? 1 : 0;
  return count;
}

/// The BSP of a generated scene (geometry's generate_scene), built once.
inline const BuildResult& built_generated(const std::string& generator, const std::string& params) {
  static std::map<std::string, std::unique_ptr<BuildResult>> cache;
  auto& slot = cache[generator + params];
  if (!slot) slot = std::make_unique<BuildResult>(build_bsp(generate_scene(generator, params)));
  return *slot;
}

/// The pinwheel's three strips, each built as a model of its own.
inline const std::vector<BspModel>& pinwheel_strips() {
  static const std::vector<BspModel> strips = [] {
    const Scene whole = generate_scene("pinwheel");
    std::vector<BspModel> out;
    for (const Object& o : whole.objects) {
      Scene one;
      one.source = "pinwheel strip " + o.name;
      one.objects = {o};
      out.push_back(build_bsp(one).model);
    }
    return out;
  }();
  return strips;
}

/// World position of a model vertex under a transform (double, as the checker gets it).
inline glm::dvec3 world_vertex(const BspModel& m, const RigidTransform& t, std::size_t v) {
  double p[3];
  world_position(m, v, p);
  const double* r = t.rotation;
  return {r[0] * p[0] + r[1] * p[1] + r[2] * p[2] + t.translation[0],
          r[3] * p[0] + r[4] * p[1] + r[5] * p[2] + t.translation[1],
          r[6] * p[0] + r[7] * p[1] + r[8] * p[2] + t.translation[2]};
}

/// The whole frame as the checker sees it: the models in the scene's order, each model's translucent
/// triangles in its own BSP order for the eye in its frame, as one triangle list over all vertices,
/// moved exactly (`exact[i]`: model i's exact vertices, BuildResult::exact_vertices). Returns the exact
/// order violations for the world eye.
inline std::size_t scene_violations(const SceneOrder& scene, const std::vector<const ExactPoints*>& exact,
                                    const std::vector<uint32_t>& model_order, const View& view) {
  auto moved = std::make_shared<ExactPoints::Impl>();
  std::vector<Triangle> draw;
  std::vector<uint32_t> indices;
  uint32_t plane_base = 0;
  for (uint32_t i : model_order) {
    const BspModel& m = scene.model(i);
    const ExactPoints::Impl& own = exact.at(i)->impl();
    const double* r = scene.transform(i).rotation;
    const double* t = scene.transform(i).translation;
    const uint32_t base = static_cast<uint32_t>(moved->exact.size());
    uint32_t planes = 0;
    for (std::size_t v = 0; v < own.exact.size(); ++v) {
      const ExactKernel::Point_3& p = own.exact[v];
      moved->exact.emplace_back(r[0] * p.x() + r[1] * p.y() + r[2] * p.z() + t[0],
                                r[3] * p.x() + r[4] * p.y() + r[5] * p.z() + t[1],
                                r[6] * p.x() + r[7] * p.y() + r[8] * p.z() + t[2]);
      moved->approx.push_back(world_vertex(m, scene.transform(i), v));
      std::vector<uint32_t> ids;
      if (v < own.planes.size())
        for (uint32_t id : own.planes[v]) {
          ids.push_back(plane_base + id);  // ids of different models must not meet
          planes = std::max(planes, id + 1);
        }
      moved->planes.push_back(std::move(ids));
    }
    plane_base += planes;
    back_to_front_indices(m, scene.local_view(i, view), OrderMethod::Bsp, indices);
    for (std::size_t k = 0; k < indices.size(); k += 3)
      draw.push_back({base + indices[k], base + indices[k + 1], base + indices[k + 2]});
  }
  const glm::dvec3 eye(view.eye[0], view.eye[1], view.eye[2]);
  return count_order_violations(ExactPoints(moved), draw, eye).violations;
}

}  // namespace lucent::test
