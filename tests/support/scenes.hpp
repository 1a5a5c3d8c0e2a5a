// Test scenes made in code, shared by the tests and the robustness cases (bench/robustness_cases.cpp).
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "lucent/geometry.hpp"

namespace lucent::test {

/// A one-triangle translucent object (orange, alpha 0.5).
inline Object triangle_object(const std::string& name, const glm::dvec3& a, const glm::dvec3& b,
                              const glm::dvec3& c) {
  Object o;
  o.name = name;
  o.mesh.positions = {a, b, c};
  o.mesh.triangles = {{0, 1, 2}};
  o.material.base_rgba = {1.0f, 0.5f, 0.25f, 0.5f};
  return o;
}

}  // namespace lucent::test
