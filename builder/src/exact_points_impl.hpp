// Internal: the exact point set behind lucent::ExactPoints. Includes CGAL; only the builder's CGAL
// translation units (exact_kernel.cpp, order_check.cpp) include it.
#pragma once

#include <vector>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <glm/glm.hpp>

#include "lucent/build.hpp"

namespace lucent {

using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;

struct ExactPoints::Impl {
  std::vector<ExactKernel::Point_3> exact;  ///< the points, exactly
  std::vector<glm::dvec3> approx;           ///< the same points rounded to double
  /// Optional hints, empty or one list per point: ids of planes known to contain the point (sorted).
  /// Points sharing a plane id are coplanar and points sharing two are collinear, exactly; the
  /// order checker uses this to skip predicates that are zero by construction (the slow case).
  std::vector<std::vector<uint32_t>> planes;
};

}  // namespace lucent
