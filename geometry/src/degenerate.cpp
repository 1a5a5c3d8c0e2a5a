// Exact degeneracy test of a triangle on double input: CGAL's filtered collinearity predicate, so that
// validation and the builder agree on which triangles have zero area (exactly, not within a tolerance).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include "lucent/geometry.hpp"

namespace lucent {

bool is_degenerate_triangle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  return CGAL::collinear(K::Point_3(a.x, a.y, a.z), K::Point_3(b.x, b.y, b.z), K::Point_3(c.x, c.y, c.z));
}

}  // namespace lucent
