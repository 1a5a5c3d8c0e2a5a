// Shared by the geometry tests: temporary files, InputError expectations, and the scene invariants
// that every loaded or generated scene must satisfy.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "lucent/geometry.hpp"
#include "support/data.hpp"

namespace lucent::test {

/// A directory of its own per test (ctest runs tests in parallel), removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() / ("lucent-geo-" + std::string(info->test_suite_name()) +
                                                      "-" + info->name() + "-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  /// Writes `content` (bytes) to `name` inside the directory and returns its path.
  std::string write(const std::string& name, const std::string& content) const {
    const std::string p = (path_ / name).string();
    std::ofstream(p, std::ios::binary) << content;
    return p;
  }
  std::string path(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// Expects `f` to throw InputError whose message contains every one of `parts`.
inline void expect_input_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    const std::string message = e.what();
    for (const std::string& part : parts)
      EXPECT_NE(message.find(part), std::string::npos)
          << "message '" << message << "' lacks '" << part << "'";
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
  }
}

/// What every scene handed to the rest of lucent guarantees.
inline void check_scene_invariants(const Scene& scene) {
  EXPECT_GT(scene.triangle_count(), 0u);
  EXPECT_FALSE(scene.cameras.empty());
  EXPECT_EQ(scene.stats.input_triangles, scene.triangle_count() + scene.stats.dropped_degenerate);
  for (const Object& o : scene.objects) {
    const Mesh& m = o.mesh;
    const std::size_t nv = m.positions.size();
    EXPECT_TRUE(m.normals.empty() || m.normals.size() == nv) << o.name;
    EXPECT_TRUE(m.colors.empty() || m.colors.size() == nv) << o.name;
    EXPECT_TRUE(m.uvs.empty() || m.uvs.size() == nv) << o.name;
    EXPECT_TRUE(m.triangle_group.empty() || m.triangle_group.size() == m.triangles.size()) << o.name;
    for (const glm::dvec3& p : m.positions)
      ASSERT_TRUE(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) << o.name;
    for (const glm::vec4& c : m.colors)
      ASSERT_TRUE(c.r >= 0 && c.r <= 1 && c.g >= 0 && c.g <= 1 && c.b >= 0 && c.b <= 1 && c.a >= 0 &&
                  c.a <= 1);
    for (const auto& t : m.triangles) {
      ASSERT_TRUE(t[0] < nv && t[1] < nv && t[2] < nv) << o.name;
      ASSERT_FALSE(is_degenerate_triangle(m.positions[t[0]], m.positions[t[1]], m.positions[t[2]])) << o.name;
    }
  }
}

/// Area-weighted centroid of a mesh's surface.
inline glm::dvec3 surface_centroid(const Mesh& m) {
  glm::dvec3 sum(0.0);
  double area = 0.0;
  for (const auto& t : m.triangles) {
    const glm::dvec3 a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
    const double w = 0.5 * glm::length(glm::cross(b - a, c - a));
    sum += w * (a + b + c) / 3.0;
    area += w;
  }
  return sum / area;
}

}  // namespace lucent::test
