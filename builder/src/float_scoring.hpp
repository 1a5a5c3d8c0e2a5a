// Internal: the splitter's side tests in floating point, with a proven error bound (bsp_splitter.cpp
// scores candidate planes with them; a filter in the manner of Shewchuk, "Adaptive precision
// floating-point arithmetic and fast robust geometric predicates", 1997).
//
// A candidate is the plane through three input points a, b, c; a vertex is given by its double
// position p (Kernel::position) and a bound e on |p - exact point| per coordinate. With
// n = (b - a) x (c - a) rounded, the vertex is proven in front when n . (p - a) > tol, behind when it
// is < -tol, where tol bounds everything that separates the computed value from the exact orient3d
// of the exact vertex (float_scoring.cpp derives it); otherwise it is undecided, and the caller asks
// the exact kernel. Every side the splitter counts is therefore the exact one: the scores, and so the
// trees, are those of exact scoring, the same on every machine and for every variant.
//
// The variants (scalar, AVX2 on a group of 4 doubles) perform the same IEEE operations in the same order (no
// fused multiply-add: the project builds with -ffp-contract=off and the AVX2 path uses no FMA), so
// they give bit-identical codes anyway. The variant is the runtime's (detail::order_kernel()): the
// fastest this processor runs, or the one a test chose.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "order_kernels.hpp"

namespace lucent::detail {

struct ScoringPlane {
  double a[3], n[3];
  double at_error, at_reach;  // tol = (at_error * e + at_reach * |p - a|_inf) + kUnderflow
};

/// The plane through a, b, c (input doubles, in the range of robust_orient3d.hpp).
ScoringPlane scoring_plane(const double a[3], const double b[3], const double c[3]);

constexpr double kUnderflow = 0x1p-1000;

/// Codes of the side tests: proven in front, proven behind, undecided.
constexpr uint8_t kScoredFront = 1, kScoredBehind = 2, kScoredOpen = 4;

/// The code of one vertex at position (x, y, z) within `error` of exact: the operations of
/// scoring_codes, one vertex at a time.
inline uint8_t scoring_code(const ScoringPlane& p, double x, double y, double z, double error) {
  const double dx = x - p.a[0], dy = y - p.a[1], dz = z - p.a[2];
  const double value = (p.n[0] * dx + p.n[1] * dy) + p.n[2] * dz;
  const double ax = std::fabs(dx), ay = std::fabs(dy), az = std::fabs(dz);
  const double axy = ax > ay ? ax : ay;  // as _mm256_max_pd
  const double reach = axy > az ? axy : az;
  const double tol = (p.at_error * error + p.at_reach * reach) + kUnderflow;
  return value > tol ? kScoredFront : value < -tol ? kScoredBehind : kScoredOpen;
}

/// The codes of vertices in groups of four, with `kernel`'s instructions: for group g (lanes 4g to
/// 4g + 3 of x, y, z, e, each a vertex's position and error bound), codes[g] gets bit l when lane l is
/// proven in front, bit 4 + l when it is proven behind (neither: open).
void scoring_groups(const ScoringPlane& plane, const double* x, const double* y, const double* z,
                    const double* e, std::size_t groups, uint8_t* codes, OrderKernel kernel);

}  // namespace lucent::detail
