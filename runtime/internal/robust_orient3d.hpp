// robust_orient3d.hpp — exact orientation signs for double inputs, internal to lucent_runtime.
//
// Filtered (a double evaluation with a proven error bound) and, when the filter cannot decide, exact
// (floating-point expansions, Shewchuk 1997). See robust_orient3d.cpp for the bounds.
//
// Range: the results are exact when every input coordinate is 0 or has a magnitude in
// [kExactMin, kExactMax] = [2^-300, 2^300] (about 4.9e-91 to 2.0e90). Then every coordinate is a multiple
// of 2^-352, every difference of two and every product of three differences is a multiple of 2^-1056, so
// no error term of the expansion arithmetic falls below the smallest subnormal (2^-1074), and nothing
// overflows (products stay below 2^910). Outside the range the results are still a sign, just not
// guaranteed.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace lucent::detail {

constexpr double kExactMin = 0x1p-300;
constexpr double kExactMax = 0x1p300;

/// True when x is 0 or |x| is in [kExactMin, kExactMax] (false for NaN and infinities).
inline bool in_exact_range(double x) {
  const double a = std::fabs(x);
  return x == 0 || (a >= kExactMin && a <= kExactMax);
}

/// Sign of orient3d(a, b, c, d) = det[b - a; c - a; d - a] = ((b - a) x (c - a)) . (d - a):
/// +1, 0 or -1, exact. Positive when d is on the side that (b - a) x (c - a) points to.
int orient3d_sign(const double a[3], const double b[3], const double c[3], const double d[3]);

/// orient3d_sign for one plane (a, b, c) and many points: the plane's share of the filter, computed once.
struct PlaneFilter {
  double a[3];
  double n[3], weight[3];  // (b - a) x (c - a) as the filter rounds it, and its permanent's factors
};
PlaneFilter plane_filter(const double a[3], const double b[3], const double c[3]);

/// out[i] = the sign of orient3d(a, b, c, (x[i], y[i], z[i])) where the filter proves it (+1 or -1), 2
/// where it cannot (orient3d_sign_exact decides those; 0 is never proven here). The filter is
/// orient3d_sign's, operation for operation: a sign it proves is the sign orient3d_sign returns.
void filtered_orient3d_signs(const PlaneFilter& f, const double* x, const double* y, const double* z,
                             std::size_t count, int8_t* out);

/// The filter's value of orient3d(a, b, c, d), for f = plane_filter(a, b, c), with a proven bound on its
/// error: |value - orient3d(a, b, c, d)| <= bound (in range).
struct FilteredValue {
  double value, bound;
};
FilteredValue filtered_orient3d_value(const PlaneFilter& f, const double d[3]);

/// Sign of ((b - a) x (c - a)) . v, exact (v is a direction, not a point, so it is not rounded).
int cross_dot_sign(const double a[3], const double b[3], const double c[3], const double v[3]);

/// The same two predicates without the filter: always the expansion arithmetic (for tests).
int orient3d_sign_exact(const double a[3], const double b[3], const double c[3], const double d[3]);
int cross_dot_sign_exact(const double a[3], const double b[3], const double c[3], const double v[3]);

/// Exact signs of the three components of (b - a) x (c - a). All zero: a, b, c are collinear.
void cross_signs(const double a[3], const double b[3], const double c[3], int out[3]);

/// How far a stored normal may be from the exact one, per component, relative: the traversal's filter
/// relies on it and validate_lbsp_model checks it with normal_fits_points.
constexpr double kNormalRelativeError = 0x1p-46;

/// Exact test that n is, per component, within kNormalRelativeError (relative) of a positive multiple
/// of N = (b - a) x (c - a): the signs of n and N agree component by component (zeros included) and
/// the ratios |n_k| / |N_k| differ by at most a factor 1 + 2^-45; then lambda = (max + min) / 2 of
/// the ratios gives |n_k - lambda N_k| <= 2^-46 lambda |N_k|. False when N = 0. n must be in range.
bool normal_fits_points(const double n[3], const double a[3], const double b[3], const double c[3]);

/// cross_signs and normal_fits_points without their filters: always the expansion arithmetic (for
/// tests; the filtered ones fall back to these when the filter cannot decide).
void cross_signs_exact(const double a[3], const double b[3], const double c[3], int out[3]);
bool normal_fits_points_exact(const double n[3], const double a[3], const double b[3], const double c[3]);

}  // namespace lucent::detail
