// Internal: the exact point set behind lucent::ExactPoints. Includes CGAL; only CGAL translation units
// (geometry/src/exact_kernel.cpp, sorting/src/order_check.cpp, sorting/src/bsp_exact.cpp) include it.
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
};

}  // namespace lucent
