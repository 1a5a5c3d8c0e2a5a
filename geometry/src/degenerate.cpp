// Exact predicates on double input (CGAL). Placeholder until the kernel lands.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "lucent/geometry.hpp"

namespace lucent {

bool is_degenerate_triangle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  return CGAL::collinear(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z));
}

}  // namespace lucent
